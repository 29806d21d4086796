#pragma once
// Scalar losses with their gradients. All of them reduce by the MEAN over the N = rows * cols elements of
// the prediction (for a 1 x B batch that is the mean over the batch); per-sample weights multiply each
// element's loss before the mean (they are NOT renormalised by their sum), as in PyTorch's
// BCEWithLogitsLoss(weight=w) / mse_loss with reduction='mean'.
// Every function writes the gradient of the returned loss w.r.t. its first argument into `grad` (same shape,
// overwritten, may alias neither input) and never allocates. Losses are accumulated in double.
#include "nn/tensor.hpp"

namespace ss::nn {

// Binary cross-entropy on logits x with targets y in [0, 1]:
//   L = (1/N) sum_i w_i * [ max(x_i, 0) - x_i y_i + log(1 + exp(-|x_i|)) ]   (= -y log s(x) - (1-y) log(1-s(x)))
//   dL/dx_i = w_i * (sigmoid(x_i) - y_i) / N.
float bce_with_logits(ConstMatrixRef logits, ConstMatrixRef targets, ConstMatrixRef weights, MatrixRef grad);
float bce_with_logits(ConstMatrixRef logits, ConstMatrixRef targets, MatrixRef grad);  // all w_i = 1

// Mean squared error (no 1/2 factor):
//   L = (1/N) sum_i w_i (p_i - t_i)^2,   dL/dp_i = 2 w_i (p_i - t_i) / N.
float mse(ConstMatrixRef pred, ConstMatrixRef target, ConstMatrixRef weights, MatrixRef grad);
float mse(ConstMatrixRef pred, ConstMatrixRef target, MatrixRef grad);  // all w_i = 1

}  // namespace ss::nn
