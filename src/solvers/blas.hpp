#pragma once
// Fortran BLAS/LAPACK symbols used by dynkern (OpenBLAS). Declared here so
// that no BLAS header is needed anywhere, public or private.

#include <cstddef>

extern "C" {
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta, double* c,
            const int* ldc, std::size_t, std::size_t);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha, const double* a,
            const int* lda, const double* beta, double* c, const int* ldc, std::size_t, std::size_t);
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda, double* b,
             const int* ldb, int* info, std::size_t);
int openblas_get_num_threads(void);
void openblas_set_num_threads(int);
}

namespace dynkern::blas {

inline int to_int(long v) { return static_cast<int>(v); }

/// Address space OpenBLAS maps per thread, on the thread's first BLAS call,
/// for its work buffer. Measured with Debian 12's OpenBLAS 0.3.21 (gdb on a
/// blocked process: blas_memory_alloc → mmap of 134217728 bytes). When that
/// mapping fails OpenBLAS retries it forever, so a process under a tight
/// `ulimit -v` would hang instead of failing: `BlasThreads` checks first.
inline constexpr double kOpenBlasBufferBytes = 128.0 * 1024.0 * 1024.0;

/// Runs a scope with OpenBLAS at `threads` threads — fewer when the
/// address-space limit leaves room for fewer work buffers — and restores the
/// previous count on exit. Throws `ResourceError` when not even the calling
/// thread's buffer fits. Create it on the calling thread, outside parallel
/// regions. dynkern runs OpenBLAS multi-threaded only in the `lapack`
/// Cholesky backend; CHOLMOD runs it at one thread (`SingleThreadedBlas`).
class BlasThreads {
 public:
  explicit BlasThreads(int threads);
  ~BlasThreads();
  BlasThreads(const BlasThreads&) = delete;
  BlasThreads& operator=(const BlasThreads&) = delete;

  /// The thread count OpenBLAS runs with in this scope.
  int threads() const { return threads_; }

 private:
  int previous_;
  int threads_;
};

/// C ← α·op(A)·op(B) + β·C (column-major).
inline void gemm(char ta, char tb, long m, long n, long k, double alpha, const double* a, long lda, const double* b,
                 long ldb, double beta, double* c, long ldc) {
  const int im = to_int(m), in = to_int(n), ik = to_int(k), ilda = to_int(lda), ildb = to_int(ldb),
            ildc = to_int(ldc);
  dgemm_(&ta, &tb, &im, &in, &ik, &alpha, a, &ilda, b, &ildb, &beta, c, &ildc, 1, 1);
}

/// C ← α·A·Aᵀ + β·C on the lower (uplo = 'L') triangle of C (n × n), A n × k.
inline void syrk(char uplo, char trans, long n, long k, double alpha, const double* a, long lda, double beta,
                 double* c, long ldc) {
  const int in = to_int(n), ik = to_int(k), ilda = to_int(lda), ildc = to_int(ldc);
  dsyrk_(&uplo, &trans, &in, &ik, &alpha, a, &ilda, &beta, c, &ildc, 1, 1);
}

/// LAPACK dpotrf on the lower triangle; returns LAPACK's info.
inline int potrf_lower(long n, double* a, long lda) {
  const char uplo = 'L';
  const int in = to_int(n), ilda = to_int(lda);
  int info = 0;
  dpotrf_(&uplo, &in, a, &ilda, &info, 1);
  return info;
}

/// LAPACK dpotrs: solves L·Lᵀ·X = B in place with L from `potrf_lower`;
/// returns LAPACK's info. Used as a reference by the benchmarks only (its
/// dtrsm is not bitwise reproducible across thread counts).
inline int potrs_lower(long n, long nrhs, const double* a, long lda, double* b, long ldb) {
  const char uplo = 'L';
  const int in = to_int(n), inrhs = to_int(nrhs), ilda = to_int(lda), ildb = to_int(ldb);
  int info = 0;
  dpotrs_(&uplo, &in, &inrhs, a, &ilda, b, &ildb, &info, 1);
  return info;
}

}  // namespace dynkern::blas
