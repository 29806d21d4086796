#pragma once
// Internal to the NN engine's AVX-512 kernels: what the fp32 kernel (gemm_kernel.cpp) and the bf16
// kernel (gemm_bf16.cpp) share. Both keep a tile of up to 64 rows x 6 columns of C in fp32 registers;
// the epilogues here finish such a tile (scale, bias, activation, activation gradient, bias gradient),
// column_tiles() cuts a row panel into tiles of 6, 4, 2 and 1 columns, and split_row_tiles() hands row
// tiles to the engine's threads. Only included where __AVX512F__ is defined.
#include <immintrin.h>

#include <algorithm>
#include <atomic>

#include "nn/gemm_kernel.hpp"
#include "nn/parallel.hpp"

namespace ss::nn::detail::tiles {

constexpr int kNR = 6;           // columns per full tile
constexpr Index kTileRows = 64;  // rows per full tile (four 16-float vectors)

// The MV x NR accumulators of a broadcast tile, set to zero: the fp32 and the bf16 kernel both start
// each tile from them.
template <int MV, int NR>
inline void zero_accumulators(__m512 (&acc)[MV][NR]) {
#pragma GCC unroll 16
  for (int j = 0; j < NR; ++j)
#pragma GCC unroll 4
    for (int v = 0; v < MV; ++v) acc[v][j] = _mm512_setzero_ps();
}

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

// r[q] (16 floats) = column q of the 16 x 16 block whose rows were r[0..15].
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

// The activation-gradient epilogue of kAct, with or without the bias-gradient sum.
template <Activation kAct, class Run>
void with_act_grad(const Epilogue& e, Run&& run) {
  if (e.db) return run(EpiActGrad<kAct, true>{e.post, e.ldpost, e.cols, e.db});
  return run(EpiActGrad<kAct, false>{e.post, e.ldpost, e.cols, e.db});
}

// Calls run(epi) with the epilogue object that implements `e` (kind and activation fixed at compile time).
template <class Run>
void with_epilogue(float alpha, float beta, const Epilogue& e, Run&& run) {
  using K = Epilogue::Kind;
  if (e.kind == K::store) return run(EpiStore{alpha, beta});
  if (e.kind == K::bias_act) {
    if (e.act == Activation::relu) return run(EpiBiasAct<true, true>{e.bias, e.post, e.ldpost});
    if (e.act == Activation::identity) return run(EpiBiasAct<false, true>{e.bias, e.post, e.ldpost});
    return run(EpiBiasAct<false, false>{e.bias, e.post, e.ldpost});
  }
  switch (e.act) {
    case Activation::identity: return with_act_grad<Activation::identity>(e, run);
    case Activation::relu: return with_act_grad<Activation::relu>(e, run);
    case Activation::tanh: return with_act_grad<Activation::tanh>(e, run);
    case Activation::elu: return with_act_grad<Activation::elu>(e, run);
  }
}

// Columns [j_begin, j_end) of one row panel as tiles of 6 columns, then one each of 4, 2 and 1 for the
// rest: tile.template operator()<NR>(j) computes the tile whose first column is j.
template <class Tile>
inline void column_tiles(Index j_begin, Index j_end, const Tile& tile) {
  Index j = j_begin;
  for (; j + kNR <= j_end; j += kNR) tile.template operator()<kNR>(j);
  Index rem = j_end - j;
  if (rem >= 4) {
    tile.template operator()<4>(j);
    j += 4;
    rem -= 4;
  }
  if (rem >= 2) {
    tile.template operator()<2>(j);
    j += 2;
    rem -= 2;
  }
  if (rem >= 1) tile.template operator()<1>(j);
}

// Row tile t (rows 64t .. min(m, 64t + 64)) on this thread, as the vector count MV and last-vector mask
// that its rows need: rows.template operator()<MV>(t, i0, mlast).
template <class Rows>
inline void row_tile(Index t, Index m, const Rows& rows) {
  const Index i0 = t * kTileRows;
  const Index r = std::min(kTileRows, m - i0);
  if (r > 48)
    rows.template operator()<4>(t, i0, tail_mask(r - 48));
  else if (r > 32)
    rows.template operator()<3>(t, i0, tail_mask(r - 32));
  else if (r > 16)
    rows.template operator()<2>(t, i0, tail_mask(r - 16));
  else
    rows.template operator()<1>(t, i0, tail_mask(r));
}

// With more than one engine thread and a product of at least kParallelMacs, runs rows(t, t + 1) for every
// row tile across the threads and returns true; otherwise does nothing and returns false.
template <class Rows>
bool split_row_tiles(Index tiles, double macs, const Rows& rows) {
  const int threads = num_threads();
  if (threads <= 1 || tiles < 2 || macs < kParallelMacs || inside_parallel_region()) return false;
  // Row tiles go out one at a time to whichever thread asks next (parallel_items): a descheduled thread
  // holds up at most the tile it is computing, and which thread computes a tile does not change its values.
  parallel_items(static_cast<int>(tiles), [&rows](int t) { rows(t, t + 1); });
  return true;
}

}  // namespace ss::nn::detail::tiles
