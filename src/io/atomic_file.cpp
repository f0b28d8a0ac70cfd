#include "dynkern/io/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <streambuf>

#include "dynkern/core/error.hpp"

namespace dynkern {

// ---- the registry of live temporary files (read by the signal handler) ----
//
// Fixed storage, atomics and unlink only: everything the handler touches is
// async-signal-safe. A slot is 0 (free), 1 (being filled) or 2 (live). A
// path registered before its file is created and released after the rename,
// so a signal in between unlinks at worst a name that does not exist.

namespace {

constexpr int kSlots = 64;
struct TempSlot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
TempSlot temp_slots[kSlots];

int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (temp_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(temp_slots[i].path, path.c_str(), path.size() + 1);
      temp_slots[i].state.store(2);
      return i;
    }
  }
  return -1;  // more than 64 at once: removed by the destructor, not on a signal
}

void release_temporary(int slot) {
  if (slot >= 0) temp_slots[slot].state.store(0);
}

void remove_live_temporaries() {
  for (TempSlot& s : temp_slots) {
    if (s.state.load() == 2) ::unlink(s.path);
  }
}

void on_signal(int sig, siginfo_t* info, void*) {
  // The kernel's SIGXFSZ for our own write beyond RLIMIT_FSIZE comes with our
  // pid: returning lets that write fail with EFBIG, which the writer reports.
  if (sig == SIGXFSZ && info != nullptr && info->si_code == SI_USER && info->si_pid == ::getpid()) return;
  const int saved = errno;
  remove_live_temporaries();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, sig);
  ::pthread_sigmask(SIG_UNBLOCK, &mask, nullptr);
  ::raise(sig);
  errno = saved;
}

std::string temporary_name(const std::string& file) {
  static std::atomic<unsigned> counter{0};
  return file + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

// Removes "<file>.tmp.<pid>.<k>" files of processes that no longer exist
// (left by a kill -9 or a power cut). A live process keeps its files, and so
// does a reused pid: conservative, never a file another writer still uses.
void remove_stale_temporaries(const std::string& file) {
  const std::filesystem::path p(file);
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  const std::string prefix = p.filename().string() + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string_view name(e->d_name);
    if (!name.starts_with(prefix)) continue;
    const std::string_view rest = name.substr(prefix.size());
    const auto dot = rest.find('.');
    if (dot == 0 || dot == std::string_view::npos || rest.find_first_not_of("0123456789.") != std::string_view::npos) continue;
    const long pid = std::strtol(std::string(rest.substr(0, dot)).c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) ::unlink((dir + "/" + std::string(name)).c_str());
  }
  ::closedir(d);
}

}  // namespace

void remove_temporary_files_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_sigaction = on_signal;
    sa.sa_flags = SA_SIGINFO | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

// ---- the stream buffer: write(2) on a descriptor, keeping the first errno ----

class AtomicOutputFile::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd) { setp(data_, data_ + sizeof data_); }
  int error() const { return error_; }
  bool drain() { return flush_buffer(); }

 protected:
  int_type overflow(int_type c) override {
    if (!flush_buffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n < static_cast<std::streamsize>(sizeof data_) / 2) return std::streambuf::xsputn(s, n);
    if (!flush_buffer() || !write_all(s, static_cast<std::size_t>(n))) return 0;
    return n;
  }
  int sync() override { return flush_buffer() ? 0 : -1; }

 private:
  bool flush_buffer() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    setp(data_, data_ + sizeof data_);
    return write_all(data_, n);
  }
  bool write_all(const char* p, std::size_t n) {
    if (error_ != 0) return false;
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    return true;
  }

  int fd_;
  int error_ = 0;
  char data_[1 << 16];
};

// ---- AtomicOutputFile ----

AtomicOutputFile::AtomicOutputFile(std::string path, bool /*binary*/)
    : path_(std::move(path)), target_(resolve_output(path_)), stream_(nullptr) {
  switch (target_.kind) {
    case OutputKind::Stream: fd_ = target_.fd; break;
    case OutputKind::Device: fd_ = ::open(target_.file.c_str(), O_WRONLY | O_CLOEXEC); break;
    case OutputKind::Replace:
      remove_stale_temporaries(target_.file);
      for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
        temp_path_ = temporary_name(target_.file);
        slot_ = register_temporary(temp_path_);
        fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd_ < 0) {
          const int e = errno;
          release_temporary(slot_);
          slot_ = -1;
          errno = e;
          if (e != EEXIST) break;  // EEXIST: a stale file of a reused pid; try the next name
        }
      }
      break;
  }
  if (fd_ < 0) throw IoError("cannot write '" + path_ + "': " + std::strerror(errno));
  buffer_ = std::make_unique<Buffer>(fd_);
  stream_.rdbuf(buffer_.get());
}

AtomicOutputFile::~AtomicOutputFile() {
  if (state_ != State::Committed) discard();
}

void AtomicOutputFile::discard() noexcept {
  if (fd_ >= 0 && target_.kind != OutputKind::Stream) ::close(fd_);
  fd_ = -1;
  if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
  release_temporary(slot_);
  slot_ = -1;
  state_ = State::Discarded;
}

void AtomicOutputFile::finish() {
  if (state_ != State::Open) return;
  bool ok = buffer_->drain() && !stream_.bad();
  int error = buffer_->error();
  if (fd_ >= 0 && target_.kind != OutputKind::Stream) {
    if (::close(fd_) != 0 && ok) {
      ok = false;
      error = errno;
    }
    fd_ = -1;
  }
  if (!ok) {
    discard();
    throw IoError("cannot write '" + path_ + "': " + (error != 0 ? std::strerror(error) : "write failed"));
  }
  state_ = State::Finished;
}

void AtomicOutputFile::commit() {
  if (state_ == State::Committed) return;
  if (state_ == State::Discarded) throw IoError("cannot write '" + path_ + "': an earlier write failed");
  finish();
  if (target_.kind == OutputKind::Replace && std::rename(temp_path_.c_str(), target_.file.c_str()) != 0) {
    const int e = errno;
    discard();
    throw IoError("cannot write '" + path_ + "': " + std::strerror(e));
  }
  release_temporary(slot_);
  slot_ = -1;
  temp_path_.clear();
  state_ = State::Committed;
}

void commit_all(std::initializer_list<AtomicOutputFile*> files) {
  for (AtomicOutputFile* f : files) {
    if (f != nullptr) f->finish();
  }
  for (AtomicOutputFile* f : files) {
    if (f != nullptr) f->commit();
  }
}

}  // namespace dynkern
