// Test peer: a real CUPS ippeveprinter on a free loopback port, accepting model/3mf, with a
// private D-Bus daemon (ippeveprinter needs one for Avahi even with -r off). Everything it
// starts is killed and reaped in the destructor; its spool directory is kept (-k) so a test
// can compare the received document byte for byte.
#pragma once

#include <cups/ipp.h>

#include <sys/types.h>

#include <string>
#include <vector>

namespace cs::testing {

class IppTestPrinter {
 public:
  // `command`: the -c program run per job (default /bin/true: jobs finish at once).
  // `attributes`: an ippeveprinter -a file (ipptool ATTR lines) that describes the printer,
  // e.g. a PWG 5100.21 3D printer; it must list model/3mf in document-format-supported.
  explicit IppTestPrinter(std::string command = "/bin/true", std::string attributes = {});
  ~IppTestPrinter();
  IppTestPrinter(const IppTestPrinter&) = delete;
  IppTestPrinter& operator=(const IppTestPrinter&) = delete;

  bool running() const { return port_ > 0; }
  int port() const { return port_; }
  const std::string& dir() const { return dir_; }
  std::string spool_dir() const { return dir_ + "/spool"; }
  // Documents the printer received ("N-NAME.dat"), sorted by job id.
  std::vector<std::string> documents() const;
  const std::string& error() const { return error_; }

 private:
  std::string dir_, error_;
  int port_ = 0;
  pid_t dbus_ = -1, printer_ = -1;
};

// The job attributes the printer (ippeveprinter) recorded for job `job_id`, over plain TCP;
// null when it cannot be reached. The caller ippDelete()s the response.
ipp_t* job_attributes_at_printer(int port, int job_id);

std::string read_file(const std::string& path);
std::string make_temp_dir(const std::string& tag);
void remove_tree(const std::string& path);

}  // namespace cs::testing
