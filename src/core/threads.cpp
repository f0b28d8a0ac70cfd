#include "dynkern/core/threads.hpp"

#include <omp.h>
#include <pthread.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/core/resources.hpp"

namespace dynkern {

namespace {

int default_threads() {
  static const int threads = omp_get_num_procs();
  return threads;
}

// OMP_STACKSIZE (or GOMP_STACKSIZE) as libgomp reads it: a number with an
// optional B, K, M or G suffix, K by default; 0 when unset or unreadable.
std::size_t openmp_stack_size() {
  const char* text = std::getenv("OMP_STACKSIZE");
  if (text == nullptr) text = std::getenv("GOMP_STACKSIZE");
  if (text == nullptr) return 0;
  char* end = nullptr;
  const unsigned long long value = std::strtoull(text, &end, 10);
  while (*end == ' ') ++end;
  std::size_t unit = 1024;
  switch (*end) {
    case 'b': case 'B': unit = 1; break;
    case 'k': case 'K': case '\0': unit = 1024; break;
    case 'm': case 'M': unit = std::size_t{1} << 20; break;
    case 'g': case 'G': unit = std::size_t{1} << 30; break;
    default: return 0;
  }
  return static_cast<std::size_t>(value) * unit;
}

// Tries to run `count` threads at once (each parked until all exist); returns
// how many could be created and, on failure, pthread_create's error.
struct Trial {
  int created = 0;
  int error = 0;
  std::size_t stack = 0;
};

Trial try_threads(int count) {
  struct Gate {
    pthread_mutex_t mutex = PTHREAD_MUTEX_INITIALIZER;
    pthread_cond_t open = PTHREAD_COND_INITIALIZER;
    bool go = false;
  } gate;
  auto park = [](void* p) -> void* {
    auto* g = static_cast<Gate*>(p);
    pthread_mutex_lock(&g->mutex);
    while (!g->go) pthread_cond_wait(&g->open, &g->mutex);
    pthread_mutex_unlock(&g->mutex);
    return nullptr;
  };
  Trial trial;
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  if (const std::size_t s = openmp_stack_size(); s > 0) pthread_attr_setstacksize(&attr, s);
  pthread_attr_getstacksize(&attr, &trial.stack);
  std::vector<pthread_t> threads;
  threads.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    pthread_t t;
    const int rc = pthread_create(&t, &attr, +park, &gate);
    if (rc != 0) {
      trial.error = rc;
      break;
    }
    threads.push_back(t);
  }
  pthread_attr_destroy(&attr);
  pthread_mutex_lock(&gate.mutex);
  gate.go = true;
  pthread_cond_broadcast(&gate.open);
  pthread_mutex_unlock(&gate.mutex);
  for (pthread_t t : threads) pthread_join(t, nullptr);
  trial.created = static_cast<int>(threads.size());
  return trial;
}

}  // namespace

void set_num_threads(int threads) { omp_set_num_threads(threads > 0 ? threads : default_threads()); }

void start_threads(int threads) {
  if (threads < 0 || threads > kMaxThreads) {
    throw_invalid("threads", "an integer in [0, " + std::to_string(kMaxThreads) + "] (0 = all cores)",
                  std::to_string(threads));
  }
  const int t = threads > 0 ? threads : default_threads();
  // The calling thread is the team's first member: t - 1 more are needed.
  const Trial trial = try_threads(t - 1);
  if (trial.error != 0) {
    throw ResourceError("cannot start " + std::to_string(t) + " threads: thread " + std::to_string(trial.created + 2) +
                        " failed (" + std::strerror(trial.error) + "); each reserves a " +
                        format_bytes(static_cast<double>(trial.stack)) + " stack, " + memory_budget().describe() +
                        " is available; use fewer --threads");
  }
  omp_set_num_threads(t);
  // libgomp keeps the workers of a team for the next regions of the same size.
#pragma omp parallel
  { (void)0; }
}

int num_threads() { return omp_get_max_threads(); }

}  // namespace dynkern
