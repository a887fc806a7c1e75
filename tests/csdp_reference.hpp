#pragma once
// The established reference: CSDP (Debian's libsdp-dev) on the SDP form of a
// solver problem without equality rows. Our `min c'y, B0 + sum y_i B_i >= 0`
// is CSDP's dual `min a'y, sum y_i A_i - C >= 0` with a = c, A_i = B_i,
// C = -B0; arrow blocks go in as their dense LMI matrices.
#include <filesystem>
#include <stdlib.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

extern "C" {
#include <csdp/declarations.h>
}

#include "grasplmi/solver/solver.hpp"

namespace csdp_reference {

using grasplmi::solver::Block;
using grasplmi::solver::ConeKind;
using grasplmi::solver::MatX;
using grasplmi::solver::Problem;
using grasplmi::solver::VecX;

/// CSDP reads its parameters from `param.csdp` in the working directory.
/// One that silences it is written once into a private temporary folder,
/// and each CSDP call runs there (the working directory restored after):
/// nothing lands in the caller's folder, and nothing is written per call.
class QuietFolder {
 public:
  QuietFolder() {
    static const std::filesystem::path folder = [] {
      std::string pattern = (std::filesystem::temp_directory_path() / "grasplmi_csdp_XXXXXX").string();
      if (!mkdtemp(pattern.data())) throw std::runtime_error("csdp_reference: no temporary folder");
      std::ofstream f(std::filesystem::path(pattern) / "param.csdp");
      f << "axtol=1.0e-8\natytol=1.0e-8\nobjtol=1.0e-8\npinftol=1.0e8\ndinftol=1.0e8\nmaxiter=100\n"
           "minstepfrac=0.90\nmaxstepfrac=0.97\nminstepp=1.0e-8\nminstepd=1.0e-8\nusexzgap=1\ntweakgap=0\n"
           "affine=0\nprintlevel=0\nperturbobj=0\nfastmode=0\n";
      return std::filesystem::path(pattern);
    }();
    previous_ = std::filesystem::current_path();
    std::filesystem::current_path(folder);
  }
  ~QuietFolder() { std::filesystem::current_path(previous_); }
  QuietFolder(const QuietFolder&) = delete;
  QuietFolder& operator=(const QuietFolder&) = delete;

 private:
  std::filesystem::path previous_;
};

/// The matrix of block `b` at the affine part (`var = -1`) or the
/// coefficient of variable index `a` within the block.
inline MatX block_matrix(const Block& b, int a) {
  const VecX w = a < 0 ? b.offset : VecX(b.coef.col(a));
  const int q = b.size;
  MatX M = MatX::Zero(q, q);
  if (b.kind == ConeKind::nonnegative) {
    M(0, 0) = w[0];
  } else if (b.kind == ConeKind::arrow) {
    M.diagonal().setConstant(w[0]);
    for (int i = 0; i + 1 < q; ++i) M(i, q - 1) = M(q - 1, i) = w[i + 1];
  } else {
    M = Eigen::Map<const MatX>(w.data(), q, q);
  }
  return M;
}

struct Answer {
  int status;
  double primal, dual;
  VecX y;
};

/// A problem in CSDP's own data (C, a and the constraint matrices), built
/// once, so that a benchmark times CSDP's setup and solve and not this
/// conversion. CSDP's easy_sdp reads but does not keep or free them.
class Prepared {
 public:
  explicit Prepared(const Problem& p) : k_(p.num_variables) {
    if (p.A.rows() != 0) throw std::invalid_argument("csdp_reference: equality rows not supported");
    const int nb = static_cast<int>(p.blocks.size());
    for (const auto& b : p.blocks) n_ += b.size;
    C_.nblocks = nb;
    C_.blocks = static_cast<blockrec*>(std::malloc((nb + 1) * sizeof(blockrec)));
    for (int j = 0; j < nb; ++j) {
      const Block& b = p.blocks[j];
      blockrec& r = C_.blocks[j + 1];
      r.blocksize = b.size;
      r.blockcategory = MATRIX;
      r.data.mat = static_cast<double*>(std::malloc(b.size * b.size * sizeof(double)));
      const MatX B0 = block_matrix(b, -1);
      for (int jj = 1; jj <= b.size; ++jj)
        for (int ii = 1; ii <= b.size; ++ii) r.data.mat[ijtok(ii, jj, b.size)] = -B0(ii - 1, jj - 1);
    }
    a_ = static_cast<double*>(std::malloc((k_ + 1) * sizeof(double)));
    for (int i = 0; i < k_; ++i) a_[i + 1] = p.c[i];
    constraints_ = static_cast<constraintmatrix*>(std::malloc((k_ + 1) * sizeof(constraintmatrix)));
    for (int i = 1; i <= k_; ++i) constraints_[i].blocks = nullptr;
    for (int j = nb - 1; j >= 0; --j) {  // prepend, so lists end up in block order
      const Block& b = p.blocks[j];
      for (size_t av = 0; av < b.vars.size(); ++av) {
        const int var = b.vars[av];
        const MatX M = block_matrix(b, static_cast<int>(av));
        int count = 0;
        for (int jj = 0; jj < b.size; ++jj)
          for (int ii = 0; ii <= jj; ++ii) count += M(ii, jj) != 0;
        if (count == 0) continue;
        auto* sb = static_cast<sparseblock*>(std::malloc(sizeof(sparseblock)));
        sb->blocknum = j + 1;
        sb->blocksize = b.size;
        sb->constraintnum = var + 1;
        sb->numentries = count;
        sb->issparse = 1;
        sb->nextbyblock = nullptr;
        sb->entries = static_cast<double*>(std::malloc((count + 1) * sizeof(double)));
        sb->iindices = static_cast<int*>(std::malloc((count + 1) * sizeof(int)));
        sb->jindices = static_cast<int*>(std::malloc((count + 1) * sizeof(int)));
        int e = 1;
        for (int jj = 0; jj < b.size; ++jj)
          for (int ii = 0; ii <= jj; ++ii)
            if (M(ii, jj) != 0) {
              sb->entries[e] = M(ii, jj);
              sb->iindices[e] = ii + 1;
              sb->jindices[e] = jj + 1;
              ++e;
            }
        sb->next = constraints_[var + 1].blocks;
        constraints_[var + 1].blocks = sb;
      }
    }
  }
  ~Prepared() {
    free_mat(C_);
    std::free(a_);
    for (int i = 1; i <= k_; ++i)
      for (sparseblock* sb = constraints_[i].blocks; sb;) {
        sparseblock* next = sb->next;
        std::free(sb->entries);
        std::free(sb->iindices);
        std::free(sb->jindices);
        std::free(sb);
        sb = next;
      }
    std::free(constraints_);
  }
  Prepared(const Prepared&) = delete;
  Prepared& operator=(const Prepared&) = delete;

  /// CSDP's setup (its initial point and workspaces) and solve; `status`
  /// is CSDP's return code (0 = solved). CSDP reads `param.csdp` in the
  /// working directory: run it inside a QuietFolder.
  Answer solve() const {
    struct blockmatrix X, Z;
    double* y = nullptr;
    double pobj = 0, dobj = 0;
    initsoln(n_, k_, C_, a_, constraints_, &X, &y, &Z);
    const int ret = easy_sdp(n_, k_, C_, a_, constraints_, 0.0, &X, &y, &Z, &pobj, &dobj);
    Answer ans{ret, pobj, dobj, VecX(k_)};
    for (int i = 0; i < k_; ++i) ans.y[i] = y[i + 1];
    free_mat(X);
    free_mat(Z);
    std::free(y);
    return ans;
  }

 private:
  int n_ = 0, k_ = 0;
  struct blockmatrix C_;
  double* a_ = nullptr;
  constraintmatrix* constraints_ = nullptr;
};

/// Solves with CSDP; `status` is CSDP's return code (0 = solved).
inline Answer solve(const Problem& p) {
  const Prepared prepared(p);
  const QuietFolder quiet;
  return prepared.solve();
}

}  // namespace csdp_reference
