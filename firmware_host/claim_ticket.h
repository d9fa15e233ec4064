// The claim ticket a child takes home: a short code (also the print job's name, so staff can
// match toy and child), a QR code of it, a thumbnail of the drawing and the expected ready
// time from the queue.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "printer_link/job_queue.h"
#include "session/session_ui.h"  // kAgeWarning

namespace cs::kiosk {

// "K7Q-4M2": 6 symbols from an alphabet without look-alikes (no 0/O, 1/I/L, 2/Z, 5/S, 8/B).
std::string make_claim_code();
bool is_claim_code(const std::string& code);

// QR code (libqrencode, ECC level M) as an 8-bit grey PNG, `scale` pixels per module,
// 4-module quiet zone. Returns the module count per side (0 on failure).
int write_qr_png(const std::string& text, const std::string& path, int scale, std::string* error);

// Box-filtered thumbnail of a PNG drawing, longest edge `max_edge` pixels.
bool write_thumbnail_png(const std::string& drawing, const std::string& path, int max_edge,
                         std::string* error);

struct ClaimTicket {
  std::string code;
  int64_t job_id = 0;
  int64_t ready_at = 0;  // unix seconds
  int jobs_ahead = 0;
  // The slicer's estimates for this job (filament printers); 0 = unknown, not written.
  int64_t print_time_s = 0;
  double filament_g = 0;
};
// Expected ready time: now + (jobs ahead + 1) * minutes per job.
int64_t expected_ready_time(int64_t now, int jobs_ahead, int minutes_per_job);
// How long a job takes at the printer: the slicer's estimate when the job has one, else
// minutes_per_job.
int64_t job_print_seconds(const printer::Job& job, int minutes_per_job);
// Expected ready time from the queue: now + the print time of every active job ahead and of
// `job` itself, each the slicer's estimate where there is one.
int64_t expected_ready_time(int64_t now, const std::vector<printer::Job>& ahead,
                            const printer::Job& job, int minutes_per_job);
// The ticket of a queued job: code, jobs ahead, estimates and the ready time as above.
// Returns false (ticket untouched) for an unknown job id.
bool make_claim_ticket(const printer::JobQueue& queue, int64_t job_id, int64_t now,
                       int minutes_per_job, ClaimTicket* ticket);

// Writes ticket.json (with kAgeWarning), ticket_qr.png and thumbnail.png into `dir`.
bool write_claim_ticket(const std::string& dir, const ClaimTicket& ticket,
                        const std::string& drawing, std::string* error);

}  // namespace cs::kiosk
