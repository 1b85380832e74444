#include "workers.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bpe::suite::detail {

namespace {

// ---- the wire format: raw numbers, length-prefixed strings (NaN and infinity survive) -------

class Writer {
 public:
  void u64(std::uint64_t x) { raw(&x, sizeof x); }
  void f64(double x) { raw(&x, sizeof x); }
  void str(const std::string& s) {
    u64(s.size());
    out_ += s;
  }
  void f64s(const std::vector<double>& v) {
    u64(v.size());
    raw(v.data(), v.size() * sizeof(double));
  }
  std::string take() { return std::move(out_); }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  std::uint64_t u64() {
    std::uint64_t x = 0;
    raw(&x, sizeof x);
    return x;
  }
  double f64() {
    double x = 0.0;
    raw(&x, sizeof x);
    return x;
  }
  std::string str() {
    const std::uint64_t n = u64();
    need(n);
    std::string s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::vector<double> f64s() {
    const std::uint64_t n = u64();
    // Checked before the product, which a corrupt count would overflow.
    if (n > (in_.size() - pos_) / sizeof(double)) {
      throw std::runtime_error("truncated record from a worker");
    }
    std::vector<double> v(n);
    raw(v.data(), n * sizeof(double));
    return v;
  }

 private:
  void need(std::uint64_t n) const {
    if (n > in_.size() - pos_) throw std::runtime_error("truncated record from a worker");
  }
  void raw(void* p, std::size_t n) {
    need(n);
    if (n == 0) return;  // p may be null (an empty vector's data)
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& in_;
  std::size_t pos_ = 0;
};

void put_optional(Writer& w, const std::optional<double>& x) {
  w.u64(x ? 1 : 0);
  w.f64(x.value_or(0.0));
}
std::optional<double> get_optional(Reader& r) {
  const bool has = r.u64() != 0;
  const double x = r.f64();
  return has ? std::optional<double>(x) : std::nullopt;
}

// ---- pipes ----------------------------------------------------------------------------------

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = read(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

constexpr std::uint64_t kStop = ~std::uint64_t{0};

struct Worker {
  pid_t pid = -1;
  int to_child = -1, from_child = -1;
  long running = -1;  ///< run index, -1: idle
  std::string inbox;  ///< bytes of the record being received
};

/// The worker's loop: a run index in, its record out, until told to stop.
[[noreturn]] void serve(int in, int out, const std::function<RunRecord(std::size_t)>& job,
                        const std::function<std::string(std::size_t)>& log_path) {
  signal(SIGPIPE, SIG_DFL);
  for (;;) {
    std::uint64_t k = 0;
    if (!read_all(in, &k, sizeof k) || k == kStop) _exit(0);
    // The run's messages (the simulator's on stderr, spdlog's on stdout) go to its own log, not
    // over the progress lines.
    const int log = open(log_path(k).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log >= 0) {
      std::fflush(stdout);
      dup2(log, 1);
      dup2(log, 2);
      close(log);
    }
    const std::string text = to_wire(job(k));
    std::fflush(stdout);
    struct stat st {};
    if (fstat(2, &st) == 0 && st.st_size == 0) unlink(log_path(k).c_str());  // nothing was said
    const std::uint64_t n = text.size();
    if (!write_all(out, &n, sizeof n) || !write_all(out, text.data(), text.size())) _exit(1);
  }
}

Worker spawn(const std::vector<Worker>& others, const std::function<RunRecord(std::size_t)>& job,
             const std::function<std::string(std::size_t)>& log_path) {
  int down[2], up[2];
  if (pipe(down) != 0 || pipe(up) != 0) throw std::runtime_error("cannot create a pipe");
  std::fflush(nullptr);  // or the child would write this process's buffered output again
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error(std::string("cannot fork a worker: ") + std::strerror(errno));
  if (pid == 0) {
    // The other workers' pipe ends must not stay open here, or their deaths would go unseen.
    for (const Worker& o : others) {
      close(o.to_child);
      close(o.from_child);
    }
    close(down[1]);
    close(up[0]);
    serve(down[0], up[1], job, log_path);
  }
  close(down[0]);
  close(up[1]);
  Worker w;
  w.pid = pid;
  w.to_child = down[1];
  w.from_child = up[0];
  return w;
}

std::string describe(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return std::string("killed by ") + (sig == SIGABRT ? "SIGABRT (abort)" : strsignal(sig));
  }
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

/// The last lines of a log, joined by " | ".
std::string tail(const std::string& path, std::size_t lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) all.push_back(line);
  }
  std::string out;
  for (std::size_t k = all.size() > lines ? all.size() - lines : 0; k < all.size(); ++k) {
    out += (out.empty() ? "" : " | ") + all[k];
  }
  return out;
}

}  // namespace

std::string to_wire(const RunRecord& r) {
  Writer w;
  w.u64(static_cast<std::uint64_t>(r.verdict));
  w.u64(r.figures ? 1 : 0);
  if (r.figures) {
    const Figures& f = *r.figures;
    for (double x : {f.final_err_p, f.rms_err_p, f.peak_err_p, f.track_p_final}) w.f64(x);
    w.f64s(f.reconverge_s);
    w.f64s(f.detect_s);
    put_optional(w, f.delivery_ratio);
    put_optional(w, f.delivery_expected);
  }
  w.u64(r.failed.size());
  for (const std::string& s : r.failed) w.str(s);
  w.str(r.error);
  w.u64(r.windows.size());
  for (const FaultWindowMetrics& m : r.windows) {
    w.u64(static_cast<std::uint64_t>(static_cast<std::int64_t>(m.fault)));
    w.str(m.kind);
    w.str(m.label);
    for (double x : {m.from, m.until, m.rms_err_p, m.peak_err_p, m.err_p_end, m.reconverge_s,
                     m.detect_s, m.back_t}) {
      w.f64(x);
    }
  }
  w.f64s(r.t);
  w.f64s(r.err_p);
  w.f64(r.seconds);
  return w.take();
}

RunRecord from_wire(const std::string& text) {
  Reader in(text);
  RunRecord r;
  r.verdict = static_cast<Verdict>(in.u64());
  if (in.u64() != 0) {
    Figures f;
    f.final_err_p = in.f64();
    f.rms_err_p = in.f64();
    f.peak_err_p = in.f64();
    f.track_p_final = in.f64();
    f.reconverge_s = in.f64s();
    f.detect_s = in.f64s();
    f.delivery_ratio = get_optional(in);
    f.delivery_expected = get_optional(in);
    r.figures = f;
  }
  for (std::uint64_t k = in.u64(); k > 0; --k) r.failed.push_back(in.str());
  r.error = in.str();
  for (std::uint64_t k = in.u64(); k > 0; --k) {
    FaultWindowMetrics m;
    m.fault = static_cast<int>(static_cast<std::int64_t>(in.u64()));
    m.kind = in.str();
    m.label = in.str();
    for (double* x : {&m.from, &m.until, &m.rms_err_p, &m.peak_err_p, &m.err_p_end, &m.reconverge_s,
                      &m.detect_s, &m.back_t}) {
      *x = in.f64();
    }
    r.windows.push_back(std::move(m));
  }
  r.t = in.f64s();
  r.err_p = in.f64s();
  r.seconds = in.f64();
  return r;
}

void run_in_workers(const std::vector<std::size_t>& todo, int jobs,
                    const std::function<RunRecord(std::size_t)>& job,
                    const std::function<std::string(std::size_t)>& log_path,
                    const std::function<void(std::size_t, RunRecord&&)>& done) {
  if (todo.empty()) return;
  // A worker that dies makes its pipe's write end fail: that must not kill the runner.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  struct sigaction old {};
  sigaction(SIGPIPE, &ignore, &old);

  std::size_t next = 0, finished = 0;
  std::vector<Worker> workers;
  const std::size_t n = std::min(todo.size(), static_cast<std::size_t>(std::max(1, jobs)));
  for (std::size_t w = 0; w < n; ++w) workers.push_back(spawn(workers, job, log_path));

  const auto assign = [&](Worker& w) {
    if (next >= todo.size()) return;
    const std::uint64_t k = todo[next++];
    w.running = static_cast<long>(k);
    w.inbox.clear();
    if (!write_all(w.to_child, &k, sizeof k)) --next, w.running = -1;  // dead: seen by poll
  };
  for (Worker& w : workers) assign(w);

  while (finished < todo.size()) {
    std::vector<pollfd> fds;
    for (const Worker& w : workers) fds.push_back({w.from_child, POLLIN, 0});
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("poll failed while waiting for the workers");
    }
    for (std::size_t i = 0; i < workers.size(); ++i) {
      if (fds[i].revents == 0) continue;
      Worker& w = workers[i];
      char buf[65536];
      const ssize_t got = read(w.from_child, buf, sizeof buf);
      if (got < 0 && errno == EINTR) continue;
      if (got > 0) {
        w.inbox.append(buf, static_cast<std::size_t>(got));
        std::uint64_t len = 0;
        if (w.inbox.size() >= sizeof len) std::memcpy(&len, w.inbox.data(), sizeof len);
        if (w.running >= 0 && w.inbox.size() >= sizeof len && w.inbox.size() - sizeof len >= len) {
          const std::size_t k = static_cast<std::size_t>(w.running);
          done(k, from_wire(w.inbox.substr(sizeof len, len)));
          ++finished;
          w.running = -1;
          assign(w);
        }
        continue;
      }
      // The worker died: its run (if any) is an error, and a fresh worker takes its place.
      int status = 0;
      waitpid(w.pid, &status, 0);
      close(w.to_child);
      close(w.from_child);
      const long lost = w.running;
      workers.erase(workers.begin() + static_cast<long>(i));
      if (lost >= 0) {
        RunRecord r;
        r.verdict = Verdict::kError;
        const std::string log = log_path(static_cast<std::size_t>(lost));
        const std::string last = tail(log, 3);
        r.error = "the simulation " + describe(status) + (last.empty() ? "" : ": " + last) +
                  " (log " + log + ")";
        done(static_cast<std::size_t>(lost), std::move(r));
        ++finished;
      }
      if (next < todo.size()) {
        workers.push_back(spawn(workers, job, log_path));
        assign(workers.back());
      }
      break;  // fds no longer match workers: poll again
    }
  }
  for (Worker& w : workers) {
    write_all(w.to_child, &kStop, sizeof kStop);
    close(w.to_child);
    close(w.from_child);
    int status = 0;
    waitpid(w.pid, &status, 0);
  }
  sigaction(SIGPIPE, &old, nullptr);
}

}  // namespace bpe::suite::detail
