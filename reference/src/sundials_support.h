#pragma once
// Internal to cdi::reference: RAII owners of the SUNDIALS handles, checked
// calls, and the check that the SUNDIALS N_Vector is the one linked. Not
// installed.
#include <cvode/cvode.h>
#include <dlfcn.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>
#include <string>

namespace cdi::reference::internal {

// Simbody's libSimTKmath carries an old SUNDIALS N_Vector with the same
// symbol names; if it won the link, CVODE would get foreign vectors.
inline void CheckSundialsIsTheOneLinked() {
  Dl_info info{};
  const void* fn = reinterpret_cast<const void*>(&N_VNew_Serial);
  if (dladdr(fn, &info) == 0 || info.dli_fname == nullptr ||
      std::string(info.dli_fname).find("sundials") == std::string::npos) {
    throw std::runtime_error(std::string("N_VNew_Serial resolves to '") + (info.dli_fname ? info.dli_fname : "?") +
                             "': expected libsundials_nvecserial (link SUNDIALS before Simbody)");
  }
}

// ---- RAII owners of the SUNDIALS handles -----------------------------------

inline void Check(int flag, const char* what) {
  if (flag < 0) {
    throw std::runtime_error(std::string("SUNDIALS: ") + what + " failed: " + CVodeGetReturnFlagName(flag));
  }
}

template <typename T>
T* CheckPtr(T* p, const char* what) {
  if (p == nullptr) throw std::runtime_error(std::string("SUNDIALS: ") + what + " returned null");
  return p;
}

struct Context {
  SUNContext ctx = nullptr;
  Context() { Check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create"); }
  ~Context() { SUNContext_Free(&ctx); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};
struct Vector {
  N_Vector v;
  Vector(sunindextype n, SUNContext ctx) : v(CheckPtr(N_VNew_Serial(n, ctx), "N_VNew_Serial")) {}
  ~Vector() { N_VDestroy(v); }
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  double* data() { return N_VGetArrayPointer(v); }
};
struct DenseMatrix {
  SUNMatrix m;
  DenseMatrix(sunindextype n, SUNContext ctx) : m(CheckPtr(SUNDenseMatrix(n, n, ctx), "SUNDenseMatrix")) {}
  ~DenseMatrix() { SUNMatDestroy(m); }
  DenseMatrix(const DenseMatrix&) = delete;
  DenseMatrix& operator=(const DenseMatrix&) = delete;
};
struct DenseSolver {
  SUNLinearSolver s;
  DenseSolver(N_Vector y, SUNMatrix a, SUNContext ctx) : s(CheckPtr(SUNLinSol_Dense(y, a, ctx), "SUNLinSol_Dense")) {}
  ~DenseSolver() { SUNLinSolFree(s); }
  DenseSolver(const DenseSolver&) = delete;
  DenseSolver& operator=(const DenseSolver&) = delete;
};
struct Cvode {
  void* mem;
  explicit Cvode(SUNContext ctx) : mem(CheckPtr(CVodeCreate(CV_BDF, ctx), "CVodeCreate")) {}
  ~Cvode() { CVodeFree(&mem); }
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
};

}  // namespace cdi::reference::internal
