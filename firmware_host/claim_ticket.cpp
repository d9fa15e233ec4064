#include "firmware_host/claim_ticket.h"

#include <png.h>
#include <qrencode.h>
#include <sys/random.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <vector>

#include "firmware_host/session_store.h"

namespace cs::kiosk {
namespace {
constexpr char kAlphabet[] = "ACDEFGHJKMNPQRTUVWXY34679";
constexpr int kAlphabetSize = sizeof kAlphabet - 1;

bool write_png_atomic(const std::string& path, png_image& image, const void* pixels,
                      std::string* error) {
  const std::string tmp = path + ".tmp";
  if (!png_image_write_to_file(&image, tmp.c_str(), 0, pixels, 0, nullptr)) {
    if (error) *error = "cannot write " + path + ": " + image.message;
    std::remove(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename " + tmp;
    return false;
  }
  return true;
}
}  // namespace

std::string make_claim_code() {
  std::string code;
  while (code.size() < 7) {
    if (code.size() == 3) {
      code += '-';
      continue;
    }
    unsigned char b;
    if (getrandom(&b, 1, 0) != 1) return {};
    if (b >= 250) continue;  // 250 = 10 * 25: no modulo bias
    code += kAlphabet[b % kAlphabetSize];
  }
  return code;
}

bool is_claim_code(const std::string& code) {
  if (code.size() != 7 || code[3] != '-') return false;
  for (std::size_t i = 0; i < code.size(); ++i)
    if (i != 3 && !std::strchr(kAlphabet, code[i])) return false;
  return true;
}

int write_qr_png(const std::string& text, const std::string& path, int scale, std::string* error) {
  QRcode* qr = QRcode_encodeString(text.c_str(), 0, QR_ECLEVEL_M, QR_MODE_8, 1);
  if (!qr) {
    if (error) *error = "QR encoding failed";
    return 0;
  }
  const int modules = qr->width, quiet = 4;
  const int side = (modules + 2 * quiet) * scale;
  std::vector<png_byte> pixels(static_cast<std::size_t>(side) * side, 255);
  for (int y = 0; y < modules; ++y)
    for (int x = 0; x < modules; ++x)
      if (qr->data[y * modules + x] & 1)  // bit 0: dark module
        for (int dy = 0; dy < scale; ++dy)
          std::fill_n(&pixels[static_cast<std::size_t>((y + quiet) * scale + dy) * side +
                              (x + quiet) * scale],
                      scale, png_byte{0});
  QRcode_free(qr);
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(side);
  image.height = static_cast<png_uint_32>(side);
  image.format = PNG_FORMAT_GRAY;
  return write_png_atomic(path, image, pixels.data(), error) ? modules : 0;
}

bool write_thumbnail_png(const std::string& drawing, const std::string& path, int max_edge,
                         std::string* error) {
  png_image in{};
  in.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&in, drawing.c_str())) {
    if (error) *error = "cannot read the drawing: " + std::string(in.message);
    return false;
  }
  in.format = PNG_FORMAT_RGB;
  const int w = static_cast<int>(in.width), h = static_cast<int>(in.height);
  if (w <= 0 || h <= 0 || w > 20000 || h > 20000) {
    png_image_free(&in);
    if (error) *error = "drawing has an unusable size";
    return false;
  }
  std::vector<png_byte> src(PNG_IMAGE_SIZE(in));
  if (!png_image_finish_read(&in, nullptr, src.data(), 0, nullptr)) {
    if (error) *error = "cannot decode the drawing: " + std::string(in.message);
    return false;
  }
  const double f = std::min(1.0, static_cast<double>(max_edge) / std::max(w, h));
  const int tw = std::max(1, static_cast<int>(w * f)), th = std::max(1, static_cast<int>(h * f));
  std::vector<png_byte> dst(static_cast<std::size_t>(tw) * th * 3);
  for (int y = 0; y < th; ++y) {
    const int y0 = y * h / th, y1 = std::max(y0 + 1, (y + 1) * h / th);
    for (int x = 0; x < tw; ++x) {
      const int x0 = x * w / tw, x1 = std::max(x0 + 1, (x + 1) * w / tw);
      for (int c = 0; c < 3; ++c) {
        long sum = 0;
        for (int yy = y0; yy < y1; ++yy)
          for (int xx = x0; xx < x1; ++xx)
            sum += src[(static_cast<std::size_t>(yy) * w + xx) * 3 + c];
        dst[(static_cast<std::size_t>(y) * tw + x) * 3 + c] =
            static_cast<png_byte>(sum / ((y1 - y0) * (x1 - x0)));
      }
    }
  }
  png_image out{};
  out.version = PNG_IMAGE_VERSION;
  out.width = static_cast<png_uint_32>(tw);
  out.height = static_cast<png_uint_32>(th);
  out.format = PNG_FORMAT_RGB;
  return write_png_atomic(path, out, dst.data(), error);
}

int64_t expected_ready_time(int64_t now, int jobs_ahead, int minutes_per_job) {
  return now + int64_t{jobs_ahead + 1} * minutes_per_job * 60;
}

int64_t job_print_seconds(const printer::Job& job, int minutes_per_job) {
  if (job.estimated_print_s > 0) return static_cast<int64_t>(std::ceil(job.estimated_print_s));
  return int64_t{minutes_per_job} * 60;
}

int64_t expected_ready_time(int64_t now, const std::vector<printer::Job>& ahead,
                            const printer::Job& job, int minutes_per_job) {
  int64_t t = now + job_print_seconds(job, minutes_per_job);
  for (const printer::Job& j : ahead) t += job_print_seconds(j, minutes_per_job);
  return t;
}

bool make_claim_ticket(const printer::JobQueue& queue, int64_t job_id, int64_t now,
                       int minutes_per_job, ClaimTicket* ticket) {
  const std::optional<printer::Job> job = queue.get(job_id);
  if (!job) return false;
  const std::vector<printer::Job> ahead = queue.active_jobs_ahead_of(job_id);
  ticket->code = job->claim_code;
  ticket->job_id = job_id;
  ticket->jobs_ahead = static_cast<int>(ahead.size());
  ticket->print_time_s =
      job->estimated_print_s > 0 ? static_cast<int64_t>(std::ceil(job->estimated_print_s)) : 0;
  ticket->filament_g = job->filament_g;
  ticket->ready_at = expected_ready_time(now, ahead, *job, minutes_per_job);
  return true;
}

bool write_claim_ticket(const std::string& dir, const ClaimTicket& t, const std::string& drawing,
                        std::string* error) {
  if (!write_qr_png("CREATURESHOP:" + t.code, dir + "/ticket_qr.png", 8, error)) return false;
  if (!write_thumbnail_png(drawing, dir + "/thumbnail.png", 256, error)) return false;
  nlohmann::json j = {{"format", "creatureshop.ticket"},
                      {"version", 1},
                      {"claim_code", t.code},
                      {"job_id", t.job_id},
                      {"ready_at", t.ready_at},
                      {"jobs_ahead", t.jobs_ahead},
                      {"age_warning", kAgeWarning},
                      {"qr", "ticket_qr.png"},
                      {"thumbnail", "thumbnail.png"}};
  if (t.print_time_s > 0) j["estimated_print_s"] = t.print_time_s;
  if (t.filament_g > 0) j["filament_g"] = t.filament_g;
  return write_file_atomic(dir + "/ticket.json", j.dump(2) + "\n", error);
}

}  // namespace cs::kiosk
