// The tune's journal, DIR/journal.jsonl: every evaluation appended as it is made, so a tune that
// was stopped, killed or lost its machine resumes (--resume) to the result an uninterrupted run
// gives, bit for bit; and the lock that keeps two tunes out of one folder.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "sltune/tune/tuner.hpp"

namespace sltune::io {

/// Append-only, one checksummed JSON record a line (`JSON FNV1A64HEX`), numbers in exact
/// hexfloat; the first line fingerprints the run (journal_fingerprint). Each record is written
/// with one write(2) as it is made and fsynced at least every 2 s (and on close).
class Journal : public tune::EvaluationLog {
 public:
  /// A new journal at `path` (replacing one there). Throws IoError.
  static std::unique_ptr<Journal> create(const std::string& path, const std::string& fingerprint);
  /// The journal at `path`, read back to be replayed and then appended to. A truncated last
  /// line (no newline: the write a crash cut short) is dropped, and `warning` says so; a
  /// journal of another run (fingerprint), a corrupt record or a missing file is refused with
  /// ConfigError naming the file and the line.
  static std::unique_ptr<Journal> resume(const std::string& path, const std::string& fingerprint,
                                         std::string* warning);
  /// The journal at `path` to be replayed and never written (`record` does nothing): another
  /// run's evaluations taken as they are. Refused like resume; a truncated last line is dropped.
  static std::unique_ptr<Journal> read(const std::string& path, const std::string& fingerprint);
  ~Journal() override;
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const eval::Evaluation* replay(int index, const std::vector<double>& x, bool gradient) override;
  void record(int index, int stage, const std::vector<double>& x, bool gradient,
              const eval::Evaluation& e) override;
  /// Written by another build (the header's build string differs): its first record is
  /// recomputed and compared bit for bit before any is replayed; the same bits on every x86-64
  /// build with FMA of one compiler are what tools/test checks.
  bool unconfirmed(int index) const override;
  void confirm(int index, const eval::Evaluation& fresh) override;
  /// How many evaluations the journal held when it was opened.
  int recorded() const { return static_cast<int>(records_.size()); }

 private:
  struct Record {
    std::vector<double> x;
    bool gradient = false;
    eval::Evaluation evaluation;
  };
  Journal(std::string path, int fd, std::vector<Record> records);
  static std::unique_ptr<Journal> open(const std::string& path, const std::string& fingerprint,
                                       std::string* warning, bool append);
  void write_line(const std::string& json);

  std::string path_;
  int fd_;  ///< -1 for a journal only read
  std::vector<Record> records_;
  std::string other_build_;  ///< the build that wrote it when not this one
  std::chrono::steady_clock::time_point last_sync_;
};

/// What makes a journal's records valid for a run: the problem file's bytes (and those of the
/// trajectory files its cases read), the options that
/// change the result (stages, budgets, restarts, seed, tolerances, per-case; not the threads),
/// the program's version (not its build: a journal of another build is confirmed instead).
std::string journal_fingerprint(const std::string& problem_file, const tune::TuneOptions& options,
                                const std::vector<std::string>& reference_files = {});

/// DIR/.sltune.lock held (flock) while the object lives: a second tune into DIR is refused with
/// ConfigError. The kernel drops the lock when the process ends, even by kill -9.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_;
};

}  // namespace sltune::io
