// RAII ownership of CHOLMOD objects (cholmod_l_* = SuiteSparse_long indices throughout).
#pragma once

#include <cholmod.h>

namespace scantwin::socp {

class CholmodCommon {
 public:
  CholmodCommon() { cholmod_l_start(&c_); }
  ~CholmodCommon() { cholmod_l_finish(&c_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &c_; }

 private:
  cholmod_common c_;
};

// Owns one CHOLMOD object; Common must outlive it (declare the CholmodCommon member first).
struct CholmodSparseDeleter {
  cholmod_common* c;
  void operator()(cholmod_sparse* A) const { cholmod_l_free_sparse(&A, c); }
};
struct CholmodFactorDeleter {
  cholmod_common* c;
  void operator()(cholmod_factor* L) const { cholmod_l_free_factor(&L, c); }
};
struct CholmodDenseDeleter {
  cholmod_common* c;
  void operator()(cholmod_dense* X) const { cholmod_l_free_dense(&X, c); }
};

}  // namespace scantwin::socp
