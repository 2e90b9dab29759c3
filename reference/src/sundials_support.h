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

// ---- One integrator over an ODE object ------------------------------------

// CVODE's right-hand side for an ODE object with Rhs(t, const double* y,
// double* ydot): an exception becomes -1, an unrecoverable failure (CVODE
// reports CV_RHSFUNC_FAIL).
template <typename Ode>
int RhsOf(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  try {
    static_cast<Ode*>(user)->Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  } catch (...) {
    return -1;
  }
}

// CVODE's BDF method with a dense direct linear solver over `ode` (size(),
// Initial(double* y), Rhs as RhsOf needs), from y = ode.Initial at t = 0,
// with scalar tolerances and at most 10^6 internal steps to each output
// time. `ode` must outlive it.
struct DenseBdf {
  Context ctx;
  Vector y;
  Cvode cv;
  DenseMatrix a;
  DenseSolver ls;

  template <typename Ode>
  DenseBdf(Ode& ode, double rtol, double atol)
      : ctx(), y(ode.size(), ctx.ctx), cv(ctx.ctx), a(ode.size(), ctx.ctx), ls(y.v, a.m, ctx.ctx) {
    ode.Initial(y.data());
    Check(CVodeInit(cv.mem, RhsOf<Ode>, 0.0, y.v), "CVodeInit");
    Check(CVodeSStolerances(cv.mem, rtol, atol), "CVodeSStolerances");
    Check(CVodeSetUserData(cv.mem, &ode), "CVodeSetUserData");
    Check(CVodeSetMaxNumSteps(cv.mem, 1000000), "CVodeSetMaxNumSteps");
    Check(CVodeSetLinearSolver(cv.mem, ls.s, a.m), "CVodeSetLinearSolver");
  }
};

}  // namespace cdi::reference::internal
