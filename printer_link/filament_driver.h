// PrinterDriver for multi-material filament printers running Marlin over USB serial
// (CDC-ACM). The job's document is the sliced G-code (see pipeline/print/prusa_slicer.h);
// submit() opens the printer, sets the line coding, completes the M110 handshake and then
// streams on a thread of its own (MarlinStreamer); job_status() maps the stream to job phases:
//
//   handshake/streaming/cancelling -> kProcessing     paused    -> kStopped
//   done -> kCompleted   cancelled -> kCanceled       failed    -> kAborted (printer error)
//   interrupted -> DriverErrc::kRefused "link lost ..." : the spooler marks the job
//                  interrupted at once and it is never resumed automatically.
//
// A submit that reaches no printer (nothing opened or no handshake) returns kNoPrinter, so
// the job goes back to `queued`.
#pragma once

#include <memory>
#include <string>

#include "printer_link/cdc_acm_port.h"
#include "printer_link/marlin_streamer.h"
#include "printer_link/printer_driver.h"

namespace cs::printer {

struct FilamentDriverOptions {
  std::string usb_id;  // empty: the first device; "VVVV:PPPP" or "VVVV:PPPP:SERIAL"
  LineCoding line_coding;
  MarlinStreamOptions stream;
  std::chrono::milliseconds cancel_wait{20000};  // how long cancel() waits for the sequence
};

class FilamentDriver : public PrinterDriver {
 public:
  // Progress of a job this driver streams (or streamed); nullopt for an unknown id.
  virtual std::optional<StreamProgress> progress(int job_id) const = 0;
};

std::unique_ptr<FilamentDriver> make_filament_driver(std::shared_ptr<UsbBackend> backend,
                                                     FilamentDriverOptions options = {});

}  // namespace cs::printer
