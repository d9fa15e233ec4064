#include "tests/printer_link/ipp_test_printer.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cups/cups.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

extern char** environ;

namespace cs::testing {
namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string make_temp_dir(const std::string& tag) {
  std::string templ = (fs::temp_directory_path() / ("cs-" + tag + "-XXXXXX")).string();
  if (!mkdtemp(templ.data())) return {};
  return templ;
}

void remove_tree(const std::string& path) {
  std::error_code ec;
  if (!path.empty()) fs::remove_all(path, ec);
}

namespace {
int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  int port = 0;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::getsockname(s, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  ::close(s);
  return port;
}

bool port_accepts(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(s);
  return ok;
}

pid_t spawn(const std::vector<std::string>& args, const std::string& log,
            const std::vector<std::string>& extra_env) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  for (auto& e : extra_env) env_store.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

void stop(pid_t& pid) {
  if (pid <= 0) return;
  ::kill(pid, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid, nullptr, WNOHANG) == pid) {
      pid = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  pid = -1;
}
}  // namespace

IppTestPrinter::IppTestPrinter(std::string command, std::string attributes) {
  dir_ = make_temp_dir("ipp");
  fs::create_directories(spool_dir());
  const std::string bus_conf = dir_ + "/bus.conf";
  const std::string bus_sock = dir_ + "/bus.sock";
  std::ofstream(bus_conf)
      << "<!DOCTYPE busconfig PUBLIC \"-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN\" "
         "\"http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd\">\n"
         "<busconfig><type>custom</type><listen>unix:path="
      << bus_sock
      << "</listen><auth>EXTERNAL</auth><policy context=\"default\"><allow send_destination=\"*\" "
         "eavesdrop=\"true\"/>"
         "<allow receive_sender=\"*\"/><allow eavesdrop=\"true\"/><allow own=\"*\"/><allow "
         "user=\"*\"/></policy></busconfig>\n";
  dbus_ = spawn({"/usr/bin/dbus-daemon", "--config-file=" + bus_conf, "--nofork"},
                dir_ + "/dbus.log", {});
  for (int i = 0; i < 100 && !fs::exists(bus_sock); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int attempt = 0; attempt < 3 && port_ == 0; ++attempt) {
    const int port = free_loopback_port();
    std::vector<std::string> args = {
        "/usr/sbin/ippeveprinter", "-r", "off",   "-n", "localhost", "-k", "-p",
        std::to_string(port),      "-c", command, "-d", spool_dir()};
    if (attributes.empty()) {
      args.insert(args.end(), {"-f", "model/3mf", "-m", "Test 3D"});
    } else {  // ippeveprinter takes formats and model from the file then, and refuses -f / -m
      args.insert(args.end(), {"-a", attributes});
    }
    args.push_back("Test 3D");
    printer_ =
        spawn(args, dir_ + "/ippeveprinter.log", {"DBUS_SYSTEM_BUS_ADDRESS=unix:path=" + bus_sock});
    for (int i = 0; i < 250 && printer_ > 0; ++i) {  // at most 5 s
      if (port_accepts(port)) {
        port_ = port;
        break;
      }
      if (::waitpid(printer_, nullptr, WNOHANG) == printer_) printer_ = -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (port_ == 0) stop(printer_);
  }
  if (port_ == 0) error_ = "ippeveprinter did not start; see " + dir_ + "/ippeveprinter.log";
}

IppTestPrinter::~IppTestPrinter() {
  stop(printer_);
  stop(dbus_);
  if (!std::getenv("CS_KEEP_TEST_DIRS")) remove_tree(dir_);
}

std::vector<std::string> IppTestPrinter::documents() const {
  std::vector<std::pair<int, std::string>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(spool_dir(), ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".dat")
      found.push_back({std::atoi(name.c_str()), entry.path()});
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [id, path] : found) out.push_back(path);
  return out;
}

ipp_t* job_attributes_at_printer(int port, int job_id) {
  http_t* http =
      httpConnect2("127.0.0.1", port, nullptr, AF_UNSPEC, HTTP_ENCRYPTION_NEVER, 1, 5000, nullptr);
  if (!http) return nullptr;
  ipp_t* request = ippNewRequest(IPP_OP_GET_JOB_ATTRIBUTES);
  char uri[256];
  httpAssembleURI(HTTP_URI_CODING_ALL, uri, sizeof uri, "ipp", nullptr, "127.0.0.1", port,
                  "/ipp/print");
  ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_URI, "printer-uri", nullptr, uri);
  ippAddInteger(request, IPP_TAG_OPERATION, IPP_TAG_INTEGER, "job-id", job_id);
  ippAddString(request, IPP_TAG_OPERATION, IPP_TAG_KEYWORD, "requested-attributes", nullptr, "all");
  ipp_t* response = cupsDoRequest(http, request, "/ipp/print");
  httpClose(http);
  return response;
}

}  // namespace cs::testing
