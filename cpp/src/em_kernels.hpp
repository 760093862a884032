#pragma once
// Internal: fused per-component passes of the EM steps for D <= kMaxFusedDim on SSE2 (baseline
// x86-64). Each kernel reads every point once and keeps its partial sums in registers, where the
// generic Eigen code makes one pass over the points per matrix entry (its scatter is D(D+1)/2
// separate dot products, each a latency-bound reduction). Returns false when the case is not
// covered (larger D, no SSE2): the caller then runs the generic code.

#include <Eigen/Core>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace genlfd::detail {

// Fixed-size kernels exist for every D up to this one. Their cost follows the D^2 work per point;
// on the generic path a whole EM iteration costs ~1.8x more at the same D (measured D = 7..16,
// N = 1000, K = 4, P = 2). 12 covers t, a 3-D position, three angles, gripper, depth and two
// spare dims; each D adds ~10 kB of code.
inline constexpr int kMaxFusedDim = 12;

#if defined(__SSE2__)
namespace kernels {

// The per-point loops over i and j must unroll completely, so that the arrays indexed by them
// are registers (or fixed stack slots) and not loops with indexed loads: from D = 8 on, GCC's
// default limits leave them rolled, which cost 1.4x per EM iteration at D = 9.
#define GENLFD_UNROLL _Pragma("GCC unroll 16")
static_assert(kMaxFusedDim <= 16, "GENLFD_UNROLL must unroll the loops of every fused D");

inline double hsum(__m128d v) { return _mm_cvtsd_f64(_mm_add_sd(v, _mm_unpackhi_pd(v, v))); }

// out[n] = c - 0.5 |Linv x_n - v|^2 over the (N x D) structure-of-arrays X.
template <int D>
void quad(const Eigen::MatrixXd& X, const Eigen::MatrixXd& linv, const Eigen::VectorXd& v,
          double c, double* out) {
  const Eigen::Index N = X.rows();
  const double* x[D];
  __m128d L[D][D], nv[D];
  for (int i = 0; i < D; ++i) {
    x[i] = X.col(i).data();
    nv[i] = _mm_set1_pd(-v(i));
    for (int j = 0; j <= i; ++j) L[i][j] = _mm_set1_pd(linv(i, j));
  }
  const __m128d cc = _mm_set1_pd(c), half = _mm_set1_pd(-0.5);
  Eigen::Index n = 0;
  for (; n + 2 <= N; n += 2) {
    __m128d xv[D];
    GENLFD_UNROLL
    for (int i = 0; i < D; ++i) xv[i] = _mm_loadu_pd(x[i] + n);
    __m128d q = _mm_setzero_pd();
    GENLFD_UNROLL
    for (int i = 0; i < D; ++i) {
      __m128d y = nv[i];
      GENLFD_UNROLL
      for (int j = 0; j <= i; ++j) y = _mm_add_pd(y, _mm_mul_pd(L[i][j], xv[j]));
      q = _mm_add_pd(q, _mm_mul_pd(y, y));
    }
    _mm_storeu_pd(out + n, _mm_add_pd(cc, _mm_mul_pd(half, q)));
  }
  for (; n < N; ++n) {
    double q = 0.0;
    for (int i = 0; i < D; ++i) {
      double y = -v(i);
      for (int j = 0; j <= i; ++j) y += linv(i, j) * x[j][n];
      q += y * y;
    }
    out[n] = c - 0.5 * q;
  }
}

// Weighted mean (D) and weighted scatter sum_n g_n (x_n - mu)(x_n - mu)^T (lower triangle).
template <int D>
void moments(const Eigen::MatrixXd& X, const double* g, double w_sum, double* mu, double* S) {
  const Eigen::Index N = X.rows();
  const double* x[D];
  for (int i = 0; i < D; ++i) x[i] = X.col(i).data();
  __m128d s[D];
  for (int i = 0; i < D; ++i) s[i] = _mm_setzero_pd();
  Eigen::Index n = 0;
  for (; n + 2 <= N; n += 2) {
    const __m128d gv = _mm_loadu_pd(g + n);
    GENLFD_UNROLL
    for (int i = 0; i < D; ++i) s[i] = _mm_add_pd(s[i], _mm_mul_pd(gv, _mm_loadu_pd(x[i] + n)));
  }
  double tail[D] = {};
  for (; n < N; ++n)
    for (int i = 0; i < D; ++i) tail[i] += g[n] * x[i][n];
  for (int i = 0; i < D; ++i) mu[i] = (hsum(s[i]) + tail[i]) / w_sum;

  __m128d m[D], a[D][D];
  for (int i = 0; i < D; ++i) {
    m[i] = _mm_set1_pd(mu[i]);
    for (int j = 0; j <= i; ++j) a[i][j] = _mm_setzero_pd();
  }
  for (n = 0; n + 2 <= N; n += 2) {
    const __m128d gv = _mm_loadu_pd(g + n);
    __m128d d[D];
    GENLFD_UNROLL
    for (int i = 0; i < D; ++i) d[i] = _mm_sub_pd(_mm_loadu_pd(x[i] + n), m[i]);
    GENLFD_UNROLL
    for (int i = 0; i < D; ++i) {
      const __m128d gd = _mm_mul_pd(gv, d[i]);
      GENLFD_UNROLL
      for (int j = 0; j <= i; ++j) a[i][j] = _mm_add_pd(a[i][j], _mm_mul_pd(gd, d[j]));
    }
  }
  double t2[D][D] = {};
  for (; n < N; ++n)
    for (int i = 0; i < D; ++i)
      for (int j = 0; j <= i; ++j) t2[i][j] += g[n] * (x[i][n] - mu[i]) * (x[j][n] - mu[j]);
  for (int i = 0; i < D; ++i)
    for (int j = 0; j <= i; ++j) S[i + j * D] = hsum(a[i][j]) + t2[i][j];
}

#undef GENLFD_UNROLL
}  // namespace kernels
#endif

/// Calls f(std::integral_constant<int, D>) when 1 <= d <= kMaxFusedDim; false otherwise.
template <int D = 1, class F>
bool with_fixed_dim(Eigen::Index d, F&& f) {
  if (d == D) {
    f(std::integral_constant<int, D>{});
    return true;
  }
  if constexpr (D < kMaxFusedDim) return with_fixed_dim<D + 1>(d, f);
  return false;
}

/// out (N) = c - 0.5 |linv x - v|^2 for every point; false if not handled here.
inline bool fused_quad(const Eigen::MatrixXd& X, const Eigen::MatrixXd& linv,
                       const Eigen::VectorXd& v, double c, double* out) {
#if defined(__SSE2__)
  return with_fixed_dim(X.cols(), [&](auto d) {
    kernels::quad<decltype(d)::value>(X, linv, v, c, out);
  });
#else
  (void)X, (void)linv, (void)v, (void)c, (void)out;
  return false;
#endif
}

/// mu (D) weighted mean, S (D x D column-major, lower triangle filled) weighted scatter.
inline bool fused_moments(const Eigen::MatrixXd& X, const double* g, double w_sum, double* mu,
                          double* S) {
#if defined(__SSE2__)
  return with_fixed_dim(X.cols(), [&](auto d) {
    kernels::moments<decltype(d)::value>(X, g, w_sum, mu, S);
  });
#else
  (void)X, (void)g, (void)w_sum, (void)mu, (void)S;
  return false;
#endif
}

}  // namespace genlfd::detail
