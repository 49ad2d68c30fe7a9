#include "sltune/io/journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "posix_io.hpp"
#include "sltune/error.hpp"
#include "sltune/version.hpp"

namespace sltune::io {
namespace {

using nlohmann::json;

constexpr auto kSyncEvery = std::chrono::seconds(2);

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string hex64(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// Exact text of a double (C99 hexfloat; "nan", "inf" and "-inf" as printf writes them).
std::string hexfloat(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

json hex_array(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(hexfloat(x));
  return a;
}

json hex_matrix(const std::vector<std::vector<double>>& m) {
  json a = json::array();
  for (const auto& row : m) a.push_back(hex_array(row));
  return a;
}

double unhex(const json& j) {
  const std::string s = j.get<std::string>();
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw std::invalid_argument("not a number: " + s);
  return x;
}

std::vector<double> unhex_array(const json& j) {
  std::vector<double> v;
  for (const auto& x : j) v.push_back(unhex(x));
  return v;
}

std::vector<std::vector<double>> unhex_matrix(const json& j) {
  std::vector<std::vector<double>> m;
  for (const auto& row : j) m.push_back(unhex_array(row));
  return m;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::string header_json(const std::string& fingerprint) {
  return json{{"sltune_journal", 1}, {"fingerprint", fingerprint}, {"build", build_info()}}.dump();
}

/// The JSON of a journal line, or "" when its checksum does not match.
std::string checked(const std::string& line) {
  const size_t sp = line.rfind(' ');
  if (sp == std::string::npos || line.size() - sp - 1 != 16) return "";
  const std::string body = line.substr(0, sp);
  return hex64(fnv1a(body)) == line.substr(sp + 1) ? body : "";
}

}  // namespace

Journal::Journal(std::string path, int fd, std::vector<Record> records)
    : path_(std::move(path)),
      fd_(fd),
      records_(std::move(records)),
      last_sync_(std::chrono::steady_clock::now()) {}

Journal::~Journal() {
  if (fd_ < 0) return;
  ::fsync(fd_);
  ::close(fd_);
}

void Journal::write_line(const std::string& body) {
  const std::string line = body + " " + hex64(fnv1a(body)) + "\n";
  if (!detail::write_all(fd_, line.data(), line.size()))
    throw IoError(path_, "cannot append to the journal", errno);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_sync_ >= kSyncEvery) {
    if (::fdatasync(fd_) != 0) throw IoError(path_, "cannot sync the journal", errno);
    last_sync_ = now;
  }
}

std::unique_ptr<Journal> Journal::create(const std::string& path, const std::string& fingerprint) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError(path, "cannot create the journal", errno);
  std::unique_ptr<Journal> j(new Journal(path, fd, {}));
  j->write_line(header_json(fingerprint));
  return j;
}

std::unique_ptr<Journal> Journal::resume(const std::string& path, const std::string& fingerprint,
                                         std::string* warning) {
  return open(path, fingerprint, warning, true);
}

std::unique_ptr<Journal> Journal::read(const std::string& path, const std::string& fingerprint) {
  return open(path, fingerprint, nullptr, false);
}

std::unique_ptr<Journal> Journal::open(const std::string& path, const std::string& fingerprint,
                                       std::string* warning, bool append) {
  // What to do instead, in the messages: a resume starts over, a read (--from) needs that tune.
  const std::string instead = append ? "start without --resume"
                                     : "tune into that folder again with these options, or "
                                       "drop --from";
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ConfigError(path, append ? "--resume: no journal here to resume (start without --resume)"
                                   : "--from: no journal here (expected the folder of a finished "
                                     "`sltune tune` of this problem)");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<Record> records;
  std::string build;
  size_t pos = 0, good = 0;
  for (int line = 1; pos < text.size(); ++line) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {  // the last write, cut short by a crash
      if (warning != nullptr)
        *warning = path + ":" + std::to_string(line) + ": dropped a truncated last record (" +
                   std::to_string(text.size() - pos) + " bytes); resuming from evaluation " +
                   std::to_string(records.size() + 1);
      break;
    }
    const std::string body = checked(text.substr(pos, nl - pos));
    const auto refuse = [&](const std::string& why) {
      return ConfigError(path, line, 1, why + "; the journal cannot be trusted: " + instead);
    };
    if (body.empty()) throw refuse("corrupt record (its checksum does not match)");
    json j;
    try {
      j = json::parse(body);
      if (line == 1) {
        if (!j.contains("sltune_journal")) throw refuse("not an sltune journal");
        build = j.value("build", std::string("an unnamed build"));
        if (j.at("fingerprint").get<std::string>() != fingerprint)
          throw ConfigError(
              path, line, 1,
              "the journal is of another run (the problem file, the options that "
              "change the result or the program differ); " +
                  (append ? "start without --resume or choose another --out" : instead));
      } else {
        if (j.at("i").get<int>() != static_cast<int>(records.size()) + 1)
          throw refuse("record out of order (expected evaluation " +
                       std::to_string(records.size() + 1) + ")");
        Record r;
        r.x = unhex_array(j.at("x"));
        r.gradient = j.at("grad").get<bool>();
        eval::Evaluation& e = r.evaluation;
        e.objective = unhex(j.at("f"));
        e.gradient = unhex_array(j.at("df"));
        e.constraints = unhex_array(j.at("c"));
        e.constraint_gradients = unhex_matrix(j.at("dc"));
        e.case_mode_cost = unhex_array(j.at("cost"));
        e.terms = unhex_array(j.at("t"));
        e.term_gradients = unhex_matrix(j.at("dt"));
        e.diverged = j.at("diverged").get<int>();
        records.push_back(std::move(r));
      }
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      throw refuse(std::string("unreadable record: ") + e.what());
    }
    pos = good = nl + 1;
  }
  if (good == 0) throw ConfigError(path, "the journal has no header; " + instead);
  std::unique_ptr<Journal> journal;
  if (!append) {
    journal.reset(new Journal(path, -1, std::move(records)));
  } else {
    const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) throw IoError(path, "cannot reopen the journal", errno);
    if (good < text.size() && ::ftruncate(fd, static_cast<off_t>(good)) != 0) {
      const int err = errno;
      ::close(fd);
      throw IoError(path, "cannot drop the truncated record", err);
    }
    journal.reset(new Journal(path, fd, std::move(records)));
  }
  if (build != build_info()) journal->other_build_ = build;
  return journal;
}

const eval::Evaluation* Journal::replay(int index, const std::vector<double>& x, bool gradient) {
  if (index < 1 || index > static_cast<int>(records_.size())) return nullptr;
  const Record& r = records_[index - 1];
  if (!same_bits(r.x, x) || r.gradient != gradient)
    throw ConfigError(
        path_, index + 1, 1,
        "evaluation " + std::to_string(index) +
            " of this run is not the one the journal recorded (another design point); "
            "the journal cannot be trusted: " +
            (fd_ < 0 ? std::string("tune into its folder again") : "start without --resume"));
  return &r.evaluation;
}

bool Journal::unconfirmed(int index) const {
  return index == 1 && !other_build_.empty() && !records_.empty();
}

void Journal::confirm(int index, const eval::Evaluation& fresh) {
  const eval::Evaluation& r = records_.at(index - 1).evaluation;
  const auto same_rows = [](const std::vector<std::vector<double>>& a,
                            const std::vector<std::vector<double>>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(), same_bits);
  };
  if (same_bits({r.objective}, {fresh.objective}) && same_bits(r.gradient, fresh.gradient) &&
      same_bits(r.constraints, fresh.constraints) &&
      same_rows(r.constraint_gradients, fresh.constraint_gradients) &&
      same_bits(r.case_mode_cost, fresh.case_mode_cost) && same_bits(r.terms, fresh.terms) &&
      same_rows(r.term_gradients, fresh.term_gradients) && r.diverged == fresh.diverged)
    return;
  throw ConfigError(path_, index + 1, 1,
                    "written by another build (" + other_build_ + "), whose evaluation " +
                        std::to_string(index) +
                        " differs from this "
                        "build's (objective " +
                        hexfloat(r.objective) + " against " + hexfloat(fresh.objective) +
                        "): its records cannot be trusted here; " +
                        (fd_ < 0 ? std::string("tune into its folder again with this build")
                                 : "start without --resume"));
}

void Journal::record(int index, int stage, const std::vector<double>& x, bool gradient,
                     const eval::Evaluation& e) {
  if (fd_ < 0) return;  // read, not appended to
  json j;
  j["i"] = index;
  j["stage"] = stage;
  j["grad"] = gradient;
  j["x"] = hex_array(x);
  j["f"] = hexfloat(e.objective);
  j["df"] = hex_array(e.gradient);
  j["c"] = hex_array(e.constraints);
  j["dc"] = hex_matrix(e.constraint_gradients);
  j["cost"] = hex_array(e.case_mode_cost);
  j["t"] = hex_array(e.terms);
  j["dt"] = hex_matrix(e.term_gradients);
  j["diverged"] = e.diverged;
  write_line(j.dump());
}

std::string journal_fingerprint(const std::string& problem_file, const tune::TuneOptions& o,
                                const std::vector<std::string>& reference_files) {
  auto hash = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return hex64(fnv1a(ss.str()));
  };
  std::ostringstream s;
  s << "problem " << hash(problem_file);
  for (const std::string& f : reference_files) s << "; reference " << hash(f);
  tune::option_fields(o, [&](const char* name, const auto& v, bool changes_result) {
    if (!changes_result) return;
    s << "; " << name;
    using V = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<V, std::vector<std::string>>) {
      for (const auto& item : v) s << " " << item;
    } else if constexpr (std::is_same_v<V, double>) {
      s << " " << hexfloat(v);
    } else {
      s << " " << v;
    }
  });
  s << "; sltune " << version();
  return s.str();
}

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = dir + "/.sltune.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw IoError(path, "cannot create the lock file", errno);
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    if (err == EWOULDBLOCK)
      throw ConfigError(dir,
                        "another sltune tune is writing into this folder; wait for it to "
                        "end or choose another --out");
    throw IoError(path, "cannot lock", err);
  }
}

FolderLock::~FolderLock() { ::close(fd_); }

}  // namespace sltune::io
