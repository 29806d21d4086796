// Register-blocked AVX-512 single-precision GEMM for the shapes of small MLPs (see gemm_kernel.hpp).
//
// Broadcast kernel (most products): a tile of 64 rows (four 16-float vectors, the last one masked) by up
// to 6 columns of C lives in 24 zmm accumulators; for each p it loads A(i0:i0+64, p) (a column of a
// column-major A: contiguous) and broadcasts B(p, j) for the tile's columns (measured 2-5% faster than
// 32 x 12 tiles at the network shapes). A must therefore be column-major as stored: products with
// op(A) = A^T first transpose A, one 64-row slab at a time just before the slab is used, into scratch
// (m x k floats; for the dX = W^T delta of backprop that is one weight matrix, cheap next to the
// product). B is read in place through strides for either B or B^T. No packing of B, no blocking over k:
// products whose A exceeds 4 MB (e.g. 1024 x 2048) go to Eigen's blocked kernel, measured faster there.
//
// Dot kernel (m <= 4, e.g. a critic's output layer): C(i, j) as 16-lane partial dot products of a row of
// op(A) and a column of B (both contiguous), reduced at the end.
//
// Every element is computed by the same instruction sequence wherever it sits (full or masked tile,
// any tile width, any thread), so a sub-batch of columns or a row split reproduces the full product
// bit for bit.
// GCC 12 reports false -Wuninitialized / -Wmaybe-uninitialized positives inside its own AVX-512 intrinsics
// (_mm512_undefined_* operands); silence them for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "nn/gemm_kernel.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>

#include "nn/parallel.hpp"

#if defined(__AVX512F__)
#include <immintrin.h>
#define SS_DIRECT_GEMM 1
#else
#define SS_DIRECT_GEMM 0
#endif

namespace ss::nn::detail {

namespace {
constexpr Index kMaxK = 4096;       // no blocking over k: A's 64-row panel must stay cache-resident
constexpr Index kMaxA = 1 << 20;    // floats of A (4 MB); beyond, Eigen's blocked kernel is faster
constexpr Index kMaxDim = 1 << 16;
constexpr Index kSmallM = 4;        // m <= kSmallM: dot kernel (or the transposed product for NT)
}  // namespace

bool direct_available() { return SS_DIRECT_GEMM != 0; }

bool direct_supports(bool trans_a, bool trans_b, Index m, Index n, Index k) {
  if (!SS_DIRECT_GEMM) return false;
  if (trans_a && trans_b) return false;
  return m > 0 && n > 0 && k > 0 && k <= kMaxK && m * k <= kMaxA && m <= kMaxDim && n <= kMaxDim;
}

Index direct_scratch_floats(bool trans_a, bool trans_b, Index m, Index n, Index k) {
  if (m <= kSmallM) {
    if (trans_b) return m * n;         // C^T, then transposed into C
    if (!trans_a) return m * k + 16;   // rows of A, contiguous
    return 0;                          // columns of A are the rows of op(A)
  }
  return trans_a ? m * k + 16 : 0;     // A^T for the broadcast kernel
}

#if SS_DIRECT_GEMM
namespace {

inline __mmask16 tail_mask(Index rows) {
  return rows >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << rows) - 1u);
}

// Derivative of an activation through its output y (matches act_deriv in mlp.cpp).
template <Activation A>
inline __m512 act_deriv16(__m512 y) {
  const __m512 one = _mm512_set1_ps(1.0f);
  if constexpr (A == Activation::identity) {
    return one;
  } else if constexpr (A == Activation::relu) {
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(y, _mm512_setzero_ps(), _CMP_GT_OQ), one);
  } else if constexpr (A == Activation::tanh) {
    return _mm512_sub_ps(one, _mm512_mul_ps(y, y));
  } else {  // elu: y > 0 ? 1 : y + 1
    return _mm512_mask_blend_ps(_mm512_cmp_ps_mask(y, _mm512_setzero_ps(), _CMP_GT_OQ), _mm512_add_ps(y, one), one);
  }
}

// ---- epilogues: finish(acc) stores one MV x NR tile at (i0, j0) of C (c points at that element) ----
struct EpiStore {
  float alpha, beta;
  template <int MV, int NR>
  inline void finish(__m512 (&acc)[MV][NR], float* c, Index ldc, __mmask16 mlast, Index, Index) const {
    const __m512 va = _mm512_set1_ps(alpha), vb = _mm512_set1_ps(beta);
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j)
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v) {
        const __mmask16 mk = v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast;
        float* cp = c + j * ldc + 16 * v;
        __m512 r = alpha == 1.0f ? acc[v][j] : _mm512_mul_ps(va, acc[v][j]);
        if (beta != 0.0f) r = _mm512_fmadd_ps(vb, _mm512_maskz_loadu_ps(mk, cp), r);
        _mm512_mask_storeu_ps(cp, mk, r);
      }
  }
};

// pre = acc + bias (alpha = 1, beta = 0); post = relu(pre) or pre.
template <bool Relu, bool WritePost>
struct EpiBiasAct {
  const float* bias;  // at row 0
  float* post;        // at (0, 0)
  Index ldpost;
  template <int MV, int NR>
  inline void finish(__m512 (&acc)[MV][NR], float* c, Index ldc, __mmask16 mlast, Index i0, Index j0) const {
    __m512 bv[MV];
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v)
      bv[v] = _mm512_maskz_loadu_ps(v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast, bias + i0 + 16 * v);
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j)
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v) {
        const __mmask16 mk = v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast;
        const __m512 r = _mm512_add_ps(acc[v][j], bv[v]);
        _mm512_mask_storeu_ps(c + j * ldc + 16 * v, mk, r);
        if constexpr (WritePost) {
          // max(0, r) returns r when r is NaN (NaN propagates, as Eigen's max does).
          const __m512 q = Relu ? _mm512_max_ps(_mm512_setzero_ps(), r) : r;
          _mm512_mask_storeu_ps(post + (j0 + j) * ldpost + i0 + 16 * v, mk, q);
        }
      }
  }
};

// delta = acc .* act'(post(:, col(j))) (alpha = 1, beta = 0); db += delta over the tile's columns in order.
template <Activation A, bool WithDb>
struct EpiActGrad {
  const float* post;  // at (0, 0)
  Index ldpost;
  const int* cols;
  float* db;  // at row 0
  template <int MV, int NR>
  inline void finish(__m512 (&acc)[MV][NR], float* c, Index ldc, __mmask16 mlast, Index i0, Index j0) const {
    __m512 dbv[MV];
    if constexpr (WithDb) {
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v)
        dbv[v] = _mm512_maskz_loadu_ps(v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast, db + i0 + 16 * v);
    }
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j) {
      const Index pc = cols ? cols[j0 + j] : j0 + j;
      const float* pj = post + pc * ldpost + i0;
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v) {
        const __mmask16 mk = v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast;
        __m512 d = acc[v][j];
        if constexpr (A != Activation::identity) d = _mm512_mul_ps(d, act_deriv16<A>(_mm512_maskz_loadu_ps(mk, pj + 16 * v)));
        _mm512_mask_storeu_ps(c + j * ldc + 16 * v, mk, d);
        if constexpr (WithDb) dbv[v] = _mm512_add_ps(dbv[v], d);
      }
    }
    if constexpr (WithDb) {
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v)
        _mm512_mask_storeu_ps(db + i0 + 16 * v, v + 1 < MV ? static_cast<__mmask16>(0xFFFF) : mlast, dbv[v]);
    }
  }
};

// ---- transposition ---------------------------------------------------------------------------------
inline void transpose16(__m512 r[16]) {
  __m512 t[16], u[16];
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 4; ++i) {
    u[4 * i + 0] = _mm512_shuffle_ps(t[4 * i + 0], t[4 * i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    u[4 * i + 1] = _mm512_shuffle_ps(t[4 * i + 0], t[4 * i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    u[4 * i + 2] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    u[4 * i + 3] = _mm512_shuffle_ps(t[4 * i + 1], t[4 * i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  // u[4q + s] holds, in 128-bit lane l, elements (row 4l' ... ) of 4x4 block (q, l); gather lanes.
  for (int s = 0; s < 4; ++s) {
    t[s] = _mm512_shuffle_f32x4(u[s], u[4 + s], 0x88);
    t[4 + s] = _mm512_shuffle_f32x4(u[s], u[4 + s], 0xdd);
    t[8 + s] = _mm512_shuffle_f32x4(u[8 + s], u[12 + s], 0x88);
    t[12 + s] = _mm512_shuffle_f32x4(u[8 + s], u[12 + s], 0xdd);
  }
  for (int s = 0; s < 8; ++s) {
    r[s] = _mm512_shuffle_f32x4(t[s], t[8 + s], 0x88);
    r[8 + s] = _mm512_shuffle_f32x4(t[s], t[8 + s], 0xdd);
  }
}

// dst (rows x cols, column-major, leading dimension ldd) = src^T, src (cols x rows, column-major, ld lds).
void transpose(Index rows, Index cols, const float* src, Index lds, float* dst, Index ldd) {
  Index i0 = 0;
  for (; i0 + 16 <= rows; i0 += 16) {
    Index p0 = 0;
    for (; p0 + 16 <= cols; p0 += 16) {
      __m512 r[16];
      for (int q = 0; q < 16; ++q) r[q] = _mm512_loadu_ps(src + (i0 + q) * lds + p0);
      transpose16(r);
      for (int q = 0; q < 16; ++q) _mm512_storeu_ps(dst + (p0 + q) * ldd + i0, r[q]);
    }
    for (; p0 < cols; ++p0)
      for (Index i = i0; i < i0 + 16; ++i) dst[p0 * ldd + i] = src[i * lds + p0];
  }
  for (Index i = i0; i < rows; ++i)
    for (Index p = 0; p < cols; ++p) dst[p * ldd + i] = src[i * lds + p];
}

// ---- broadcast kernel ------------------------------------------------------------------------------
// One MV x NR tile: acc = A(rows, 0:k) * B(0:k, cols); a at (i0, 0), b at (0, j0).
// BT = false: B(p, j) = b[p + j * ldb];  BT = true: B(p, j) = b[p * ldb + j].
template <int MV, int NR, bool BT, class Epi>
inline void tile(Index k, const float* __restrict a, Index lda, const float* __restrict b, Index ldb, float* c,
                 Index ldc, __mmask16 mlast, const Epi& epi, Index i0, Index j0) {
  __m512 acc[MV][NR];
#pragma GCC unroll 16
  for (int j = 0; j < NR; ++j)
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v) acc[v][j] = _mm512_setzero_ps();
  if constexpr (BT) {
    for (Index p = 0; p < k; ++p) {
      __m512 av[MV];
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v)
        av[v] = v + 1 < MV ? _mm512_loadu_ps(a + 16 * v) : _mm512_maskz_loadu_ps(mlast, a + 16 * v);
#pragma GCC unroll 16
      for (int j = 0; j < NR; ++j) {
        const __m512 bv = _mm512_set1_ps(b[j]);
#pragma GCC unroll 4
        for (int v = 0; v < MV; ++v) acc[v][j] = _mm512_fmadd_ps(av[v], bv, acc[v][j]);
      }
      a += lda;
      b += ldb;
    }
  } else {
    // Column pointers in groups of three off one base each (cheap addressing: base + {0, 1, 2} * ldb).
    for (Index p = 0; p < k; ++p) {
      __m512 av[MV];
#pragma GCC unroll 4
      for (int v = 0; v < MV; ++v)
        av[v] = v + 1 < MV ? _mm512_loadu_ps(a + 16 * v) : _mm512_maskz_loadu_ps(mlast, a + 16 * v);
#pragma GCC unroll 16
      for (int j = 0; j < NR; ++j) {
        const __m512 bv = _mm512_set1_ps(b[j * ldb + p]);
#pragma GCC unroll 4
        for (int v = 0; v < MV; ++v) acc[v][j] = _mm512_fmadd_ps(av[v], bv, acc[v][j]);
      }
      a += lda;
    }
  }
  epi.template finish<MV, NR>(acc, c, ldc, mlast, i0, j0);
}

constexpr int kNR = 6;        // columns per full tile
constexpr Index kTileRows = 64;  // rows per full tile (MV = 4)

template <int MV, bool BT, class Epi>
void tile_row(Index j_begin, Index j_end, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
              Index ldc, __mmask16 mlast, const Epi& epi, Index i0) {
  auto bcol = [&](Index j) { return BT ? b + j : b + j * ldb; };
  Index j = j_begin;
  for (; j + kNR <= j_end; j += kNR) tile<MV, kNR, BT>(k, a, lda, bcol(j), ldb, c + j * ldc, ldc, mlast, epi, i0, j);
  Index rem = j_end - j;
  if (rem >= 4) {
    tile<MV, 4, BT>(k, a, lda, bcol(j), ldb, c + j * ldc, ldc, mlast, epi, i0, j);
    j += 4;
    rem -= 4;
  }
  if (rem >= 2) {
    tile<MV, 2, BT>(k, a, lda, bcol(j), ldb, c + j * ldc, ldc, mlast, epi, i0, j);
    j += 2;
    rem -= 2;
  }
  if (rem >= 1) tile<MV, 1, BT>(k, a, lda, bcol(j), ldb, c + j * ldc, ldc, mlast, epi, i0, j);
}

struct BcastArgs {
  Index m, n, k;
  const float* a;
  Index lda;
  const float* b;
  Index ldb;
  float* c;
  Index ldc;
  // op(A) = A^T: `a` is scratch (m x k, lda = m) that each row tile first fills from the columns of
  // a_src (k x m, leading dimension lda_src), so that the transposed slab is cache-hot when used.
  const float* a_src = nullptr;
  Index lda_src = 0;
};

// Row tiles [t_begin, t_end). Columns in blocks whose B slice stays in L2 (k * nc floats <= 128 Ki).
template <bool BT, class Epi>
void bcast_rows(const BcastArgs& g, const Epi& epi, Index t_begin, Index t_end) {
  if (g.a_src) {
    const Index i0 = t_begin * kTileRows, i1 = std::min(g.m, t_end * kTileRows);
    transpose(i1 - i0, g.k, g.a_src + i0 * g.lda_src, g.lda_src, const_cast<float*>(g.a) + i0, g.lda);
  }
  const Index nc = std::max<Index>(kNR, (131072 / std::max<Index>(g.k, 1)) / kNR * kNR);
  for (Index jc = 0; jc < g.n; jc += nc) {
    const Index jc_end = std::min(g.n, jc + nc);
    for (Index t = t_begin; t < t_end; ++t) {
      const Index i0 = t * kTileRows;
      const Index rows = std::min(kTileRows, g.m - i0);
      if (rows > 48)
        tile_row<4, BT>(jc, jc_end, g.k, g.a + i0, g.lda, g.b, g.ldb, g.c + i0, g.ldc, tail_mask(rows - 48), epi, i0);
      else if (rows > 32)
        tile_row<3, BT>(jc, jc_end, g.k, g.a + i0, g.lda, g.b, g.ldb, g.c + i0, g.ldc, tail_mask(rows - 32), epi, i0);
      else if (rows > 16)
        tile_row<2, BT>(jc, jc_end, g.k, g.a + i0, g.lda, g.b, g.ldb, g.c + i0, g.ldc, tail_mask(rows - 16), epi, i0);
      else
        tile_row<1, BT>(jc, jc_end, g.k, g.a + i0, g.lda, g.b, g.ldb, g.c + i0, g.ldc, tail_mask(rows), epi, i0);
    }
  }
}

// Row tiles handed out one at a time to whichever thread asks next: a thread that is descheduled (shared
// machine) holds up at most the tile it is computing. Which thread computes a tile does not change its
// values, so the result is the same for any number of threads and any schedule.
template <bool BT, class Epi>
struct BcastJob {
  const BcastArgs* g;
  const Epi* epi;
  Index tiles;
  std::atomic<Index> next{0};
  static void run(void* self, int) {
    auto* j = static_cast<BcastJob*>(self);
    for (Index t; (t = j->next.fetch_add(1, std::memory_order_relaxed)) < j->tiles;) bcast_rows<BT>(*j->g, *j->epi, t, t + 1);
  }
};

template <bool BT, class Epi>
void bcast(const BcastArgs& g, const Epi& epi) {
  const Index tiles = (g.m + kTileRows - 1) / kTileRows;
  const int threads = num_threads();
  if (threads > 1 && tiles >= 2 && static_cast<double>(g.m) * g.n * g.k >= kParallelMacs) {
    BcastJob<BT, Epi> job{&g, &epi, tiles};
    parallel_run(static_cast<int>(std::min<Index>(threads, tiles)), &BcastJob<BT, Epi>::run, &job);
  } else if (g.a_src) {
    for (Index t = 0; t < tiles; ++t) bcast_rows<BT>(g, epi, t, t + 1);  // transpose a slab, use it at once
  } else {
    bcast_rows<BT>(g, epi, 0, tiles);
  }
}

template <bool BT>
void bcast_dispatch(const BcastArgs& g, float alpha, float beta, const Epilogue& e) {
  using K = Epilogue::Kind;
  if (e.kind == K::store) return bcast<BT>(g, EpiStore{alpha, beta});
  if (e.kind == K::bias_act) {
    if (e.act == Activation::relu) return bcast<BT>(g, EpiBiasAct<true, true>{e.bias, e.post, e.ldpost});
    if (e.act == Activation::identity) return bcast<BT>(g, EpiBiasAct<false, true>{e.bias, e.post, e.ldpost});
    return bcast<BT>(g, EpiBiasAct<false, false>{e.bias, e.post, e.ldpost});
  }
  switch (e.act) {
    case Activation::identity:
      if (e.db) return bcast<BT>(g, EpiActGrad<Activation::identity, true>{e.post, e.ldpost, e.cols, e.db});
      return bcast<BT>(g, EpiActGrad<Activation::identity, false>{e.post, e.ldpost, e.cols, e.db});
    case Activation::relu:
      if (e.db) return bcast<BT>(g, EpiActGrad<Activation::relu, true>{e.post, e.ldpost, e.cols, e.db});
      return bcast<BT>(g, EpiActGrad<Activation::relu, false>{e.post, e.ldpost, e.cols, e.db});
    case Activation::tanh:
      if (e.db) return bcast<BT>(g, EpiActGrad<Activation::tanh, true>{e.post, e.ldpost, e.cols, e.db});
      return bcast<BT>(g, EpiActGrad<Activation::tanh, false>{e.post, e.ldpost, e.cols, e.db});
    case Activation::elu:
      if (e.db) return bcast<BT>(g, EpiActGrad<Activation::elu, true>{e.post, e.ldpost, e.cols, e.db});
      return bcast<BT>(g, EpiActGrad<Activation::elu, false>{e.post, e.ldpost, e.cols, e.db});
  }
}

// ---- dot kernel (m <= 4) ---------------------------------------------------------------------------
// C(i, j) = alpha * <at row i, b column j> + beta * C(i, j); rows of op(A) at at + i * ldat, columns of B at
// b + j * ldb, both contiguous over p. Epilogue: store, or bias (+ relu) with post.
template <int M, int NJ>
inline void dot_tile(Index k, const float* at, Index ldat, const float* b, Index ldb, float out[M][NJ]) {
  __m512 acc[M][NJ];
#pragma GCC unroll 16
  for (int j = 0; j < NJ; ++j)
#pragma GCC unroll 4
    for (int i = 0; i < M; ++i) acc[i][j] = _mm512_setzero_ps();
  Index p = 0;
  for (; p + 16 <= k; p += 16) {
    __m512 av[M];
#pragma GCC unroll 4
    for (int i = 0; i < M; ++i) av[i] = _mm512_loadu_ps(at + i * ldat + p);
#pragma GCC unroll 16
    for (int j = 0; j < NJ; ++j) {
      const __m512 bv = _mm512_loadu_ps(b + j * ldb + p);
#pragma GCC unroll 4
      for (int i = 0; i < M; ++i) acc[i][j] = _mm512_fmadd_ps(av[i], bv, acc[i][j]);
    }
  }
  if (p < k) {
    const __mmask16 mk = tail_mask(k - p);
    __m512 av[M];
#pragma GCC unroll 4
    for (int i = 0; i < M; ++i) av[i] = _mm512_maskz_loadu_ps(mk, at + i * ldat + p);
#pragma GCC unroll 16
    for (int j = 0; j < NJ; ++j) {
      const __m512 bv = _mm512_maskz_loadu_ps(mk, b + j * ldb + p);
#pragma GCC unroll 4
      for (int i = 0; i < M; ++i) acc[i][j] = _mm512_fmadd_ps(av[i], bv, acc[i][j]);
    }
  }
#pragma GCC unroll 16
  for (int j = 0; j < NJ; ++j)
#pragma GCC unroll 4
    for (int i = 0; i < M; ++i) out[i][j] = _mm512_reduce_add_ps(acc[i][j]);
}

struct DotOut {
  Epilogue::Kind kind;
  Activation act;
  float alpha, beta;
  const float* bias;
  float* post;
  Index ldpost;
  inline void put(float r, float* c, Index i, Index j, Index ldc) const {
    float* cp = c + i + j * ldc;
    if (kind == Epilogue::Kind::store) {
      r = alpha == 1.0f ? r : alpha * r;
      *cp = beta == 0.0f ? r : std::fma(beta, *cp, r);
      return;
    }
    r += bias[i];
    *cp = r;
    if (act == Activation::relu)
      post[i + j * ldpost] = std::max(r, 0.0f);  // std::max(NaN, 0) is NaN
    else if (act == Activation::identity)
      post[i + j * ldpost] = r;
  }
};

template <int M, int NJ>
void dot_cols(Index n, Index k, const float* at, Index ldat, const float* b, Index ldb, float* c, Index ldc,
              const DotOut& o) {
  Index j = 0;
  float r[M][NJ];
  for (; j + NJ <= n; j += NJ) {
    dot_tile<M, NJ>(k, at, ldat, b + j * ldb, ldb, r);
    for (int jj = 0; jj < NJ; ++jj)
      for (int i = 0; i < M; ++i) o.put(r[i][jj], c, i, j + jj, ldc);
  }
  float r1[M][1];
  for (; j < n; ++j) {
    dot_tile<M, 1>(k, at, ldat, b + j * ldb, ldb, r1);
    for (int i = 0; i < M; ++i) o.put(r1[i][0], c, i, j, ldc);
  }
}

void dot(Index m, Index n, Index k, const float* at, Index ldat, const float* b, Index ldb, float* c, Index ldc,
         const DotOut& o) {
  switch (m) {
    case 1: return dot_cols<1, 16>(n, k, at, ldat, b, ldb, c, ldc, o);
    case 2: return dot_cols<2, 8>(n, k, at, ldat, b, ldb, c, ldc, o);
    case 3: return dot_cols<3, 4>(n, k, at, ldat, b, ldb, c, ldc, o);
    default: return dot_cols<4, 4>(n, k, at, ldat, b, ldb, c, ldc, o);
  }
}

}  // namespace

void gemm_direct(bool trans_a, bool trans_b, Index m, Index n, Index k, float alpha, const float* a, Index lda,
                 const float* b, Index ldb, float beta, float* c, Index ldc, const Epilogue& epi, float* scratch) {
  using K = Epilogue::Kind;
  if (m <= kSmallM && epi.kind != K::act_grad) {
    const DotOut o{epi.kind, epi.act, alpha, beta, epi.bias, epi.post, epi.ldpost};
    if (!trans_b) {
      if (trans_a) {
        dot(m, n, k, a, lda, b, ldb, c, ldc, o);  // row i of A^T = column i of A
      } else {
        // Rows of A as contiguous k-vectors (A^T, k x m column-major; at most 4 k floats).
        for (Index i = 0; i < m; ++i)
          for (Index p = 0; p < k; ++p) scratch[i * k + p] = a[i + p * lda];
        dot(m, n, k, scratch, k, b, ldb, c, ldc, o);
      }
      return;
    }
    if (!trans_a && epi.kind == K::store) {
      // C^T (n x m) = op(B)^T op(A)^T = b (n x k) * A^T, A^T(p, i) = a[i + p * lda]: broadcast kernel, then
      // C = alpha * C^T^T + beta * C.
      const BcastArgs g{n, m, k, b, ldb, a, lda, scratch, n};
      bcast<true>(g, EpiStore{1.0f, 0.0f});
      for (Index j = 0; j < n; ++j)
        for (Index i = 0; i < m; ++i) {
          const float r = alpha == 1.0f ? scratch[j + i * n] : alpha * scratch[j + i * n];
          float* cp = c + i + j * ldc;
          *cp = beta == 0.0f ? r : std::fma(beta, *cp, r);
        }
      return;
    }
  }
  BcastArgs g{m, n, k, a, lda, b, ldb, c, ldc};
  if (trans_a) {
    g.a = scratch;
    g.lda = m;
    g.a_src = a;
    g.lda_src = lda;
  }
  if (trans_b)
    bcast_dispatch<true>(g, alpha, beta, epi);
  else
    bcast_dispatch<false>(g, alpha, beta, epi);
}

#else   // !SS_DIRECT_GEMM

void gemm_direct(bool, bool, Index, Index, Index, float, const float*, Index, const float*, Index, float, float*,
                 Index, const Epilogue&, float*) {}

#endif  // SS_DIRECT_GEMM

}  // namespace ss::nn::detail
