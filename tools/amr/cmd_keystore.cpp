// amr keystore init DIR | add DIR ROBOT_ID | add-server DIR: the site's DDS Security keystore.
// Keys and certificates come from the `openssl` command line (run without a shell); governance
// and permissions documents are generated from the comm topic table and S/MIME-signed by the
// permissions CA. Re-running keeps existing keys and certificates and re-issues the documents.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "amr/comm/security.hpp"
#include "amr/comm/topics.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: amr keystore init DIR [--site NAME] [--days N]\n"
    "       amr keystore add DIR ROBOT_ID [--days N] [--force]\n"
    "       amr keystore add-server DIR [--days N] [--force]\n"
    "  init        site identity CA and permissions CA (EC P-256), signed governance document\n"
    "  add         a robot's key, certificate (CN = ROBOT_ID) and signed permissions: it may\n"
    "              write only /ROBOT_ID/pose and /ticket, and read what robots read\n"
    "  add-server  the traffic server's identity and permissions\n"
    "  --site NAME the organisation (O=) of every certificate (default \"AMR Site\")\n"
    "  --days N    validity of a new certificate and its permissions (default 825; CAs 3650)\n"
    "  --force     issue a new key and certificate even if the identity exists\n"
    "Private keys are written with mode 0600. Re-running is safe: existing CAs, keys and\n"
    "certificates are kept, governance and permissions are regenerated and re-signed.\n"
    "Turn security on with `comm: {secure: true, keystore: DIR}` (see docs/security.md).\n";

/// Runs `openssl ARGS...` (no shell); returns its stdout, throws with its stderr on failure.
std::string openssl(const std::vector<std::string>& args) {
  int out[2];
  int err[2];
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0) {
    throw std::runtime_error("pipe failed");
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    throw std::runtime_error("fork failed");
  }
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    ::umask(077);  // every file openssl creates is private to the owner
    std::vector<std::string> argv{"openssl"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargs;
    for (auto& a : argv) {
      cargs.push_back(a.data());
    }
    cargs.push_back(nullptr);
    ::execvp("openssl", cargs.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  auto drain = [](int fd) {
    std::string text;
    char buf[4096];
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof buf)) > 0) {
      text.append(buf, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return text;
  };
  std::string stdout_text = drain(out[0]);
  const std::string stderr_text = drain(err[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) {
      cmd += " " + a;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      throw std::runtime_error("cannot run `openssl` (install the openssl package)");
    }
    throw std::runtime_error("`" + cmd + "` failed: " + stderr_text);
  }
  return stdout_text;
}

void make_private_dir(const fs::path& dir) {
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace);
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
  if (!out) {
    throw std::runtime_error("cannot write " + file.string());
  }
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  if (!in) {
    throw std::runtime_error("cannot read " + file.string());
  }
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Certificates and signed documents are not secret: 0644.
void make_public(const fs::path& file) {
  fs::permissions(file,
                  fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                      fs::perms::others_read,
                  fs::perm_options::replace);
}

/// A new EC P-256 private key, mode 0600.
void new_key(const fs::path& key) {
  fs::remove(key);
  openssl(
      {"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key.string()});
  fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
}

std::string subject_of(const fs::path& cert) {
  std::string s =
      openssl({"x509", "-in", cert.string(), "-noout", "-subject", "-nameopt", "RFC2253"});
  const auto eq = s.find('=');
  s = eq == std::string::npos ? s : s.substr(eq + 1);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) {
    s.pop_back();
  }
  return s;
}

struct Site {
  fs::path dir;
  fs::path ca_dir;
  std::string name;
};

Site open_site(const fs::path& dir) {
  Site s{dir, dir / "ca", {}};
  const auto site_file = s.ca_dir / "site_name";
  for (const auto* f : {"identity_ca.pem", "identity_ca.key", "permissions_ca.pem",
                        "permissions_ca.key", "site_name"}) {
    if (!fs::exists(s.ca_dir / f)) {
      throw std::runtime_error((s.ca_dir / f).string() + " missing: run `amr keystore init " +
                               dir.string() + "` first");
    }
  }
  s.name = read_text(site_file);
  return s;
}

void sign(const Site& site, const fs::path& xml, const fs::path& p7s) {
  openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", p7s.string(), "-signer",
           (site.ca_dir / "permissions_ca.pem").string(), "-inkey",
           (site.ca_dir / "permissions_ca.key").string()});
  make_public(p7s);
}

amr::comm::GrantValidity validity_days(long long days) {
  const auto now = std::chrono::duration_cast<std::chrono::seconds>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count();
  // Start an hour back: a robot whose clock is slightly behind still accepts its grant.
  return {now - 3600, now + days * 86400};
}

int init(const fs::path& dir, const std::string& site_name) {
  if (site_name.empty() || site_name.find_first_of("/=,+\"\\<>;\n") != std::string::npos) {
    throw amr::tools::UsageError("--site: expected a name without / = , + \" \\ < > ;, got \"" +
                                 site_name + "\"");
  }
  const Site site{dir, dir / "ca", site_name};
  make_private_dir(dir);
  make_private_dir(site.ca_dir);
  make_private_dir(dir / "identities");
  for (const std::string role : {"identity", "permissions"}) {
    const auto key = site.ca_dir / (role + "_ca.key");
    const auto pem = site.ca_dir / (role + "_ca.pem");
    if (fs::exists(key) && fs::exists(pem)) {
      std::cout << "kept " << pem.string() << "\n";
      continue;
    }
    new_key(key);
    const std::string title = role == "identity" ? "Identity CA" : "Permissions CA";
    openssl({"req", "-x509", "-new", "-key", key.string(), "-sha256", "-days", "3650", "-subj",
             "/O=" + site_name + "/CN=" + site_name + " " + title, "-out", pem.string()});
    make_public(pem);
    std::cout << "created " << pem.string() << "\n";
  }
  if (!fs::exists(site.ca_dir / "site_name")) {
    write_text(site.ca_dir / "site_name", site_name);
  }
  const Site opened = open_site(dir);
  write_text(dir / "governance.xml", amr::comm::governance_xml());
  sign(opened, dir / "governance.xml", dir / "governance.p7s");
  std::cout << "signed " << (dir / "governance.p7s").string() << "\n";
  return 0;
}

int add(const fs::path& dir, const std::string& identity, bool server, long long days, bool force) {
  const Site site = open_site(dir);
  const auto files = amr::comm::keystore_paths(dir, identity);
  const auto id_dir = files.certificate.parent_path();
  make_private_dir(id_dir);
  const bool have = fs::exists(files.private_key) && fs::exists(files.certificate);
  if (have && !force) {
    std::cout << "kept " << files.certificate.string() << "\n";
  } else {
    new_key(files.private_key);
    const auto csr = id_dir / "cert.csr";
    openssl({"req", "-new", "-key", files.private_key.string(), "-subj",
             "/O=" + site.name + "/CN=" + identity, "-out", csr.string()});
    // A random 64-bit serial: re-issued certificates never repeat one.
    openssl({"x509", "-req", "-in", csr.string(), "-CA", (site.ca_dir / "identity_ca.pem").string(),
             "-CAkey", (site.ca_dir / "identity_ca.key").string(), "-set_serial",
             "0x" + openssl({"rand", "-hex", "8"}).substr(0, 16), "-sha256", "-days",
             std::to_string(days), "-out", files.certificate.string()});
    fs::remove(csr);
    make_public(files.certificate);
    std::cout << "issued " << files.certificate.string() << "\n";
  }
  const std::string subject = subject_of(files.certificate);
  const auto validity = validity_days(days);
  const std::string xml = server ? amr::comm::server_permissions_xml(subject, validity)
                                 : amr::comm::robot_permissions_xml(subject, identity, validity);
  write_text(id_dir / "permissions.xml", xml);
  sign(site, id_dir / "permissions.xml", files.permissions);
  std::cout << "signed " << files.permissions.string() << " for " << subject << "\n";
  return 0;
}

int run_keystore(std::span<const std::string> argv) {
  const amr::tools::Args args(argv, {"site", "days"}, {"force"});
  const auto& words = args.positional();
  if (words.size() < 2) {
    throw amr::tools::UsageError("expected init DIR, add DIR ROBOT_ID or add-server DIR");
  }
  const std::string& verb = words[0];
  const fs::path dir = words[1];
  const long long days = args.integer_or("days", 825);
  if (verb == "init" && words.size() == 2) {
    return init(dir, args.get_or("site", "AMR Site"));
  }
  if (verb == "add" && words.size() == 3) {
    const std::string& id = words[2];
    if (!amr::comm::valid_robot_id(id)) {
      throw amr::tools::UsageError("ROBOT_ID: expected [A-Za-z_][A-Za-z0-9_]*, got \"" + id + "\"");
    }
    if (id == amr::comm::kServerIdentity) {
      throw amr::tools::UsageError("ROBOT_ID: \"" + id +
                                   "\" is the server's identity, use add-server");
    }
    return add(dir, id, false, days, args.flag("force"));
  }
  if (verb == "add-server" && words.size() == 2) {
    return add(dir, std::string(amr::comm::kServerIdentity), true, days, args.flag("force"));
  }
  throw amr::tools::UsageError("unknown or incomplete request \"" + verb + "\"");
}

}  // namespace

AMR_REGISTER_COMMAND(keystore, "DDS Security keystore: site CAs, robot and server identities",
                     kUsage, run_keystore);
