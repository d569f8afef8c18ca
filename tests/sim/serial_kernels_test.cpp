// pneumo's serial vector kernels against SUNDIALS' own N_V*_Serial functions, bit for bit: every
// operation, every special case of its coefficients (1, -1, a = b, a = -b) and of its aliasing
// (the result in place of an operand), on vector lengths 1, 12 and 37.
#include "engine/sim/serial_kernels.h"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace pneumo::sim {
namespace {

struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using Vector = std::unique_ptr<_generic_N_Vector, VectorFree>;

// Pairs of vectors of the same values: one with SUNDIALS' kernels, one with pneumo's.
class SerialKernels : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    SUNContext raw = nullptr;
    ASSERT_EQ(SUNContext_Create(nullptr, &raw), 0);
    ctx_.reset(raw);
    n_ = GetParam();
    for (int k = 0; k < kVectors; ++k) {
      library_.emplace_back(N_VNew_Serial(n_, ctx_.get()));
      N_VEnableFusedOps_Serial(library_.back().get(), SUNTRUE);
      ours_.emplace_back(N_VNew_Serial(n_, ctx_.get()));
      N_VEnableFusedOps_Serial(ours_.back().get(), SUNTRUE);
      useOptimizedSerialKernels(ours_.back().get());
    }
    fill();
  }

  // Fresh values in every vector, the same on both sides: mixed signs and magnitudes, zeros,
  // and the mask values of IDA's id vector (1 and 0) and beyond (negative).
  void fill() {
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (int k = 0; k < kVectors; ++k) {
      for (int i = 0; i < n_; ++i) {
        double v = uniform(random_) * std::pow(10.0, static_cast<int>(uniform(random_) * 8.0));
        if ((i + k) % 7 == 3) v = 0.0;
        if (k == kMask) v = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1.0 : -2.0);
        NV_Ith_S(library_[k].get(), i) = v;
        NV_Ith_S(ours_[k].get(), i) = v;
      }
    }
  }

  N_Vector lib(int k) { return library_[k].get(); }
  N_Vector our(int k) { return ours_[k].get(); }

  // Every entry of every vector the same bit for bit on both sides.
  void expectSameVectors(const std::string& what) {
    for (int k = 0; k < kVectors; ++k) {
      for (int i = 0; i < n_; ++i) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(NV_Ith_S(lib(k), i)),
                  std::bit_cast<std::uint64_t>(NV_Ith_S(our(k), i)))
            << what << ": vector " << k << " entry " << i << " of " << n_ << ": SUNDIALS "
            << NV_Ith_S(lib(k), i) << ", pneumo " << NV_Ith_S(our(k), i);
      }
    }
  }
  static void expectSame(double library, double ours, const std::string& what) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(library), std::bit_cast<std::uint64_t>(ours))
        << what << ": SUNDIALS " << library << ", pneumo " << ours;
  }

  static constexpr int kVectors = 8;
  static constexpr int kMask = 7;
  std::unique_ptr<_SUNContext, ContextFree> ctx_;
  int n_ = 0;
  std::vector<Vector> library_, ours_;
  std::mt19937 random_{12345};
};

// Coefficients that pick each special case of the linear sums.
const std::vector<double> kCoefficients = {1.0, -1.0, 0.0, 2.5, -2.5, 1e-3};

TEST_P(SerialKernels, TheTableIsReplacedAndClonesKeepIt) {
  N_Vector v = our(0);
  EXPECT_NE(v->ops->nvlinearsum, &N_VLinearSum_Serial);
  EXPECT_NE(v->ops->nvwrmsnormmask, &N_VWrmsNormMask_Serial);
  EXPECT_NE(v->ops->nvlinearcombination, &N_VLinearCombination_Serial);
  Vector clone(N_VClone(v));
  EXPECT_EQ(clone->ops->nvlinearsum, v->ops->nvlinearsum);
  EXPECT_EQ(clone->ops->nvwsqrsummasklocal, v->ops->nvwsqrsummasklocal);
  // Creation, destruction and data access stay SUNDIALS' own.
  EXPECT_EQ(v->ops->nvclone, lib(0)->ops->nvclone);
  EXPECT_EQ(v->ops->nvdestroy, lib(0)->ops->nvdestroy);
}

TEST_P(SerialKernels, LinearSumInEveryCaseAndAliasing) {
  for (const double a : kCoefficients) {
    for (const double b : kCoefficients) {
      const std::string what = "linear sum a = " + std::to_string(a) + ", b = " + std::to_string(b);
      N_VLinearSum_Serial(a, lib(0), b, lib(1), lib(2));
      N_VLinearSum(a, our(0), b, our(1), our(2));
      expectSameVectors(what + " into a third vector");
      N_VLinearSum_Serial(a, lib(0), b, lib(1), lib(1));
      N_VLinearSum(a, our(0), b, our(1), our(1));
      expectSameVectors(what + " into y");
      N_VLinearSum_Serial(a, lib(3), b, lib(4), lib(3));
      N_VLinearSum(a, our(3), b, our(4), our(3));
      expectSameVectors(what + " into x");
      fill();
    }
  }
  // a = b and a = -b away from the unit values.
  for (const double a : {0.75, -0.75}) {
    N_VLinearSum_Serial(a, lib(0), a, lib(1), lib(2));
    N_VLinearSum(a, our(0), a, our(1), our(2));
    N_VLinearSum_Serial(a, lib(3), -a, lib(4), lib(5));
    N_VLinearSum(a, our(3), -a, our(4), our(5));
    expectSameVectors("linear sum a = +-b = " + std::to_string(a));
  }
}

TEST_P(SerialKernels, ElementwiseOperations) {
  for (const double c : kCoefficients) {
    N_VScale_Serial(c, lib(0), lib(1));
    N_VScale(c, our(0), our(1));
    N_VScale_Serial(c, lib(2), lib(2));
    N_VScale(c, our(2), our(2));
    N_VConst_Serial(c, lib(3));
    N_VConst(c, our(3));
    N_VAddConst_Serial(lib(4), c, lib(5));
    N_VAddConst(our(4), c, our(5));
    expectSameVectors("scale, const, add const with c = " + std::to_string(c));
    fill();
  }
  N_VProd_Serial(lib(0), lib(1), lib(2));
  N_VProd(our(0), our(1), our(2));
  N_VAbs_Serial(lib(3), lib(4));
  N_VAbs(our(3), our(4));
  N_VDiv_Serial(lib(5), lib(6), lib(1));
  N_VDiv(our(5), our(6), our(1));
  N_VInv_Serial(lib(0), lib(6));
  N_VInv(our(0), our(6));
  expectSameVectors("prod, abs, div, inv (with infinities from the zeros)");
}

TEST_P(SerialKernels, NormsAndReductions) {
  expectSame(N_VWrmsNorm_Serial(lib(0), lib(1)), N_VWrmsNorm(our(0), our(1)), "wrms norm");
  expectSame(N_VWrmsNormMask_Serial(lib(0), lib(1), lib(kMask)),
             N_VWrmsNormMask(our(0), our(1), our(kMask)), "masked wrms norm");
  expectSame(N_VWSqrSumLocal_Serial(lib(2), lib(3)), N_VWSqrSumLocal(our(2), our(3)),
             "weighted square sum");
  expectSame(N_VWSqrSumMaskLocal_Serial(lib(2), lib(3), lib(kMask)),
             N_VWSqrSumMaskLocal(our(2), our(3), our(kMask)), "masked weighted square sum");
  expectSame(N_VDotProd_Serial(lib(0), lib(4)), N_VDotProd(our(0), our(4)), "dot product");
  expectSame(N_VDotProdLocal(lib(0), lib(4)), N_VDotProdLocal(our(0), our(4)), "local dot product");
  expectSame(N_VMaxNorm_Serial(lib(5)), N_VMaxNorm(our(5)), "max norm");
  expectSame(N_VMaxNormLocal(lib(5)), N_VMaxNormLocal(our(5)), "local max norm");
  expectSame(N_VMin_Serial(lib(6)), N_VMin(our(6)), "min");
  expectSame(N_VMinLocal(lib(6)), N_VMinLocal(our(6)), "local min");
  expectSame(N_VWL2Norm_Serial(lib(1), lib(2)), N_VWL2Norm(our(1), our(2)), "weighted l2 norm");
  expectSame(N_VL1Norm_Serial(lib(3)), N_VL1Norm(our(3)), "l1 norm");
  expectSame(N_VL1NormLocal(lib(3)), N_VL1NormLocal(our(3)), "local l1 norm");
}

TEST_P(SerialKernels, LinearCombinationOfOneToSixVectors) {
  std::vector<double> c = {1.0, -0.5, 2.0, -1.0, 1.0, 0.3};
  for (int nvec = 1; nvec <= 6; ++nvec) {
    for (const bool inPlace : {false, true}) {
      for (const double c0 : {1.0, -1.0, 0.7}) {
        c[0] = c0;
        std::vector<N_Vector> X, Y;
        for (int k = 0; k < nvec; ++k) {
          X.push_back(lib(k));
          Y.push_back(our(k));
        }
        N_Vector zl = inPlace ? lib(0) : lib(6), zo = inPlace ? our(0) : our(6);
        ASSERT_EQ(N_VLinearCombination_Serial(nvec, c.data(), X.data(), zl), 0);
        ASSERT_EQ(N_VLinearCombination(nvec, c.data(), Y.data(), zo), 0);
        expectSameVectors("linear combination of " + std::to_string(nvec) +
                          (inPlace ? " in place" : "") + ", c0 = " + std::to_string(c0));
        fill();
      }
    }
  }
}

TEST_P(SerialKernels, ScaleAddMultiAndDotProdMulti) {
  std::vector<double> a = {1.0, -1.0, 0.25};
  for (int nvec = 1; nvec <= 3; ++nvec) {
    std::vector<N_Vector> Yl, Yo, Zl, Zo;
    for (int k = 0; k < nvec; ++k) {
      Yl.push_back(lib(1 + k));
      Yo.push_back(our(1 + k));
      Zl.push_back(lib(4 + k));
      Zo.push_back(our(4 + k));
    }
    ASSERT_EQ(N_VScaleAddMulti_Serial(nvec, a.data(), lib(0), Yl.data(), Zl.data()), 0);
    ASSERT_EQ(N_VScaleAddMulti(nvec, a.data(), our(0), Yo.data(), Zo.data()), 0);
    expectSameVectors("scale add multi of " + std::to_string(nvec));
    ASSERT_EQ(N_VScaleAddMulti_Serial(nvec, a.data(), lib(0), Yl.data(), Yl.data()), 0);
    ASSERT_EQ(N_VScaleAddMulti(nvec, a.data(), our(0), Yo.data(), Yo.data()), 0);
    expectSameVectors("scale add multi of " + std::to_string(nvec) + " in place");
    std::vector<double> dl(nvec), dout(nvec);
    ASSERT_EQ(N_VDotProdMulti_Serial(nvec, lib(0), Yl.data(), dl.data()), 0);
    ASSERT_EQ(N_VDotProdMulti(nvec, our(0), Yo.data(), dout.data()), 0);
    for (int k = 0; k < nvec; ++k) expectSame(dl[k], dout[k], "dot prod multi");
    fill();
  }
}

TEST_P(SerialKernels, VectorArrayOperations) {
  for (const double a : kCoefficients) {
    for (const double b : {1.0, -1.0, 0.5, a, -a}) {
      for (int nvec = 1; nvec <= 2; ++nvec) {
        std::vector<N_Vector> Xl = {lib(0), lib(1)}, Xo = {our(0), our(1)};
        std::vector<N_Vector> Yl = {lib(2), lib(3)}, Yo = {our(2), our(3)};
        std::vector<N_Vector> Zl = {lib(4), lib(5)}, Zo = {our(4), our(5)};
        const std::string what = "linear sum array a = " + std::to_string(a) +
                                 ", b = " + std::to_string(b) + ", " + std::to_string(nvec);
        ASSERT_EQ(N_VLinearSumVectorArray_Serial(nvec, a, Xl.data(), b, Yl.data(), Zl.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, Xo.data(), b, Yo.data(), Zo.data()), 0);
        expectSameVectors(what);
        ASSERT_EQ(N_VLinearSumVectorArray_Serial(nvec, a, Xl.data(), b, Yl.data(), Yl.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, Xo.data(), b, Yo.data(), Yo.data()), 0);
        expectSameVectors(what + " into Y");
        ASSERT_EQ(N_VLinearSumVectorArray_Serial(nvec, a, Xl.data(), b, Yl.data(), Xl.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, Xo.data(), b, Yo.data(), Xo.data()), 0);
        expectSameVectors(what + " into X");
        fill();
      }
    }
  }
  std::vector<double> c = {-1.0, 1.0, 3.0};
  for (int nvec = 1; nvec <= 3; ++nvec) {
    std::vector<N_Vector> Xl = {lib(0), lib(1), lib(2)}, Xo = {our(0), our(1), our(2)};
    std::vector<N_Vector> Zl = {lib(3), lib(4), lib(5)}, Zo = {our(3), our(4), our(5)};
    ASSERT_EQ(N_VScaleVectorArray_Serial(nvec, c.data(), Xl.data(), Zl.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray(nvec, c.data(), Xo.data(), Zo.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray_Serial(nvec, c.data(), Zl.data(), Zl.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray(nvec, c.data(), Zo.data(), Zo.data()), 0);
    ASSERT_EQ(N_VConstVectorArray_Serial(nvec, 0.125 * nvec, Xl.data()), 0);
    ASSERT_EQ(N_VConstVectorArray(nvec, 0.125 * nvec, Xo.data()), 0);
    expectSameVectors("scale and const arrays of " + std::to_string(nvec));
    fill();
    std::vector<N_Vector> Wl = {lib(6), lib(5), lib(4)}, Wo = {our(6), our(5), our(4)};
    std::vector<double> nl(nvec), no(nvec), ml(nvec), mo(nvec);
    ASSERT_EQ(N_VWrmsNormVectorArray_Serial(nvec, Xl.data(), Wl.data(), nl.data()), 0);
    ASSERT_EQ(N_VWrmsNormVectorArray(nvec, Xo.data(), Wo.data(), no.data()), 0);
    ASSERT_EQ(N_VWrmsNormMaskVectorArray_Serial(nvec, Xl.data(), Wl.data(), lib(kMask), ml.data()),
              0);
    ASSERT_EQ(N_VWrmsNormMaskVectorArray(nvec, Xo.data(), Wo.data(), our(kMask), mo.data()), 0);
    for (int k = 0; k < nvec; ++k) {
      expectSame(nl[k], no[k], "wrms norm array");
      expectSame(ml[k], mo[k], "masked wrms norm array");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Lengths, SerialKernels, ::testing::Values(1, 12, 37));

}  // namespace
}  // namespace pneumo::sim
