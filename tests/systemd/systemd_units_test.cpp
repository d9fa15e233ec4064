// Checks of the shipped systemd units with systemd's own tools. A check is skipped (with the
// reason) when the tool is missing here, never passed without running.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace {

const std::string kUnits = std::string(CS_SOURCE_DIR) + "/systemd";

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Cmd {
  int status = -1;
  std::string output;
};
Cmd run(const std::string& command) {
  Cmd c;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return c;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) c.output.append(buf, n);
  const int st = pclose(p);
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return c;
}

bool have(const std::string& tool) { return run("command -v " + tool).status == 0; }

std::string temp_dir() {
  std::string t = (fs::temp_directory_path() / "cs-systemd-XXXXXX").string();
  return mkdtemp(t.data()) ? t : "";
}

std::vector<std::string> values(const std::string& unit, const std::string& key) {
  std::vector<std::string> out;
  std::istringstream in(unit);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + "=", 0) == 0) out.push_back(line.substr(key.size() + 1));
  return out;
}

TEST(SystemdUnit, HardeningSettingsAreThere) {
  const std::string unit = read(kUnits + "/creatureshop-kiosk.service");
  ASSERT_FALSE(unit.empty());
  EXPECT_EQ(values(unit, "Type"), std::vector<std::string>{"notify"});
  EXPECT_FALSE(values(unit, "WatchdogSec").empty());
  EXPECT_EQ(values(unit, "Restart"), std::vector<std::string>{"on-failure"});
  EXPECT_FALSE(values(unit, "StartLimitBurst").empty());
  EXPECT_FALSE(values(unit, "StartLimitIntervalSec").empty());
  EXPECT_EQ(values(unit, "User"), std::vector<std::string>{"creatureshop"});
  EXPECT_EQ(values(unit, "StateDirectory"), std::vector<std::string>{"creatureshop"});
  EXPECT_EQ(values(unit, "ProtectSystem"), std::vector<std::string>{"strict"});
  EXPECT_EQ(values(unit, "DevicePolicy"), std::vector<std::string>{"closed"});
  EXPECT_EQ(values(unit, "NoNewPrivileges"), std::vector<std::string>{"yes"});
  EXPECT_EQ(values(unit, "SystemCallFilter").front(), "@system-service");
  // Devices: DRM, input, video4linux and USB only.
  for (const std::string& allow : values(unit, "DeviceAllow"))
    EXPECT_TRUE(std::regex_match(allow, std::regex("char-(drm|input|video4linux|usb_device) r?w?")))
        << allow;
  EXPECT_EQ(values(unit, "DeviceAllow").size(), 4u);
  // No IP at all: local sockets (libcups over AF_UNIX) and netlink (udev hotplug) only.
  EXPECT_EQ(values(unit, "RestrictAddressFamilies"),
            std::vector<std::string>{"AF_UNIX AF_NETLINK"});
  EXPECT_EQ(values(unit, "IPAddressDeny"), std::vector<std::string>{"any"});
  // llvmpipe needs W+X memory: the unit says so instead of silently leaving it out.
  EXPECT_EQ(values(unit, "MemoryDenyWriteExecute"), std::vector<std::string>{"no"});
  EXPECT_NE(unit.find("llvmpipe"), std::string::npos);
}

TEST(SystemdUnit, SecurityExposureIsAtMost2Point5) {
  if (!have("systemd-analyze")) GTEST_SKIP() << "systemd-analyze is not installed";
  Cmd c = run("systemd-analyze security --offline=yes --no-pager " + kUnits +
              "/creatureshop-kiosk.service");
  std::smatch m;
  const std::regex overall("Overall exposure level for creatureshop-kiosk.service: ([0-9.]+)");
  if (!std::regex_search(c.output, m, overall)) {
    if (c.output.find("--offline") != std::string::npos)
      GTEST_SKIP() << "this systemd-analyze has no --offline: " << c.output;
    FAIL() << c.output;
  }
  const double score = std::stod(m[1]);
  std::printf("systemd-analyze security exposure: %.1f\n", score);
  EXPECT_LE(score, 2.5) << c.output;
}

TEST(SystemdUnit, VerifyPasses) {
  if (!have("systemd-analyze")) GTEST_SKIP() << "systemd-analyze is not installed";
  const std::string binary = std::string(CS_BINARY_DIR) + "/bin/creatureshop-kiosk";
  if (access(binary.c_str(), X_OK) != 0) GTEST_SKIP() << "daemon not built at " << binary;
  // verify checks that ExecStart exists: point it at the build tree's daemon.
  const std::string dir = temp_dir();
  std::string unit = read(kUnits + "/creatureshop-kiosk.service");
  const std::string from = "ExecStart=/usr/bin/creatureshop-kiosk";
  ASSERT_NE(unit.find(from), std::string::npos);
  unit.replace(unit.find(from), from.size(), "ExecStart=" + binary);
  std::ofstream(dir + "/creatureshop-kiosk.service") << unit;
  Cmd c = run("systemd-analyze verify --man=no " + dir + "/creatureshop-kiosk.service");
  fs::remove_all(dir);
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(c.output, "") << "verify printed warnings";
}

TEST(SystemdUnit, SysusersAndTmpfilesApplyInAScratchRoot) {
  if (!have("systemd-sysusers") || !have("systemd-tmpfiles"))
    GTEST_SKIP() << "systemd-sysusers / systemd-tmpfiles are not installed";
  const std::string root = temp_dir();
  fs::create_directories(root + "/etc");
  fs::create_directories(root + "/usr/share/creatureshop");
  fs::copy_file(kUnits + "/kiosk.conf.example",
                root + "/usr/share/creatureshop/kiosk.conf.example");
  Cmd users =
      run("systemd-sysusers --root=" + root + " " + kUnits + "/sysusers.d/creatureshop.conf");
  ASSERT_EQ(users.status, 0) << users.output;
  EXPECT_NE(read(root + "/etc/passwd").find("creatureshop:x:"), std::string::npos);
  EXPECT_NE(read(root + "/etc/passwd").find(":/var/lib/creatureshop:/usr/sbin/nologin"),
            std::string::npos);
  Cmd files = run("systemd-tmpfiles --root=" + root + " --create " + kUnits +
                  "/tmpfiles.d/creatureshop.conf");
  ASSERT_EQ(files.status, 0) << files.output;
  struct stat st {};
  ASSERT_EQ(stat((root + "/etc/creatureshop/kiosk.conf").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(read(root + "/etc/creatureshop/kiosk.conf"), read(kUnits + "/kiosk.conf.example"));
  fs::remove_all(root);
}

// udevadm 253+ has `verify`. Before it (Debian 12 has 252), `udevadm test` reads every rules
// file and reports each problem as FILE:LINE: it runs in a private mount namespace with our
// rule (and a broken control rule) in a scratch /run/udev/rules.d and the kiosk's group in a
// scratch /etc/group, so the machine's udev is not touched. That needs root.
TEST(SystemdUnit, UdevRulesVerify) {
  if (!have("udevadm")) GTEST_SKIP() << "udevadm is not installed (Debian package udev)";
  const std::string rule = kUnits + "/udev/70-creatureshop.rules";
  if (run("udevadm verify --help").status == 0) {
    Cmd c = run("udevadm verify " + rule);
    EXPECT_EQ(c.status, 0) << c.output;
    return;
  }
  if (geteuid() != 0)
    GTEST_SKIP() << "udevadm has no `verify` (systemd < 253) and `udevadm test` in a private "
                    "mount namespace needs root";
  if (!fs::exists("/sys/class/net/lo")) GTEST_SKIP() << "no /sys/class/net/lo to run udev on";
  const std::string dir = temp_dir();
  ASSERT_FALSE(dir.empty());
  std::ofstream(dir + "/group") << read("/etc/group") << "creatureshop:x:64999:\n";
  std::ofstream(dir + "/99-broken-control.rules")
      << "ACTION==\"add\", FOO{bar}=\"x\"\nNOT A RULE\n";
  Cmd c =
      run("unshare -m sh -ec 'mount -t tmpfs cs-udev /run/udev && mkdir /run/udev/rules.d && "
          "cp " +
          rule + " " + dir +
          "/99-broken-control.rules /run/udev/rules.d/ && "
          "mount --bind " +
          dir +
          "/group /etc/group && "
          "udevadm test --action=add /sys/class/net/lo'");
  fs::remove_all(dir);
  if (c.output.find("unshare failed") != std::string::npos ||
      c.output.find("mount: ") != std::string::npos)
    GTEST_SKIP() << "no private mount namespace here: " << c.output.substr(0, 300);
  EXPECT_NE(c.output.find("Reading rules file: /run/udev/rules.d/70-creatureshop.rules"),
            std::string::npos)
      << c.output;
  // The control proves that problems are reported; our rule has none.
  EXPECT_NE(c.output.find("99-broken-control.rules:1"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("99-broken-control.rules:2"), std::string::npos) << c.output;
  std::istringstream lines(c.output);
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(line.find("70-creatureshop.rules:"), std::string::npos) << line;
}

}  // namespace
