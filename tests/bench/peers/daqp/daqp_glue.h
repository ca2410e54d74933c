/* Thin C wrapper around DAQP (kept in C so DAQP's macros, e.g. NX, ACTIVE, LOWER, never
 * meet the C++ headers). Built by build.sh, outside CMake. */
#ifndef DAQP_GLUE_H
#define DAQP_GLUE_H
#ifdef __cplusplus
extern "C" {
#endif
typedef struct DaqpGlue DaqpGlue;
typedef struct {
  double primal_tol, dual_tol, zero_tol, pivot_tol, progress_tol, fval_bound;
  int cycle_tol, iter_limit;
} DaqpGlueSettings;
/* n variables, ms simple bounds (the first ms variables), mA general rows A (row-major
 * mA x n, may be NULL when mA == 0), H row-major dense n x n. f, blower, bupper: initial
 * data (copied pointers are NOT kept: only used for the setup). Returns NULL on failure,
 * *setup_flag holds DAQP's setup return. */
DaqpGlue* daqp_glue_create(int n, int ms, int mA, const double* H, const double* A, const double* f,
                           const double* blower, const double* bupper, int* setup_flag);
/* Per solve: point the problem at f / blower / bupper (length n, ms+mA, ms+mA), call
 * update_ldp(UPDATE_v + UPDATE_d) and daqp_solve. x: length n. */
int daqp_glue_solve_one(DaqpGlue* g, const double* f, const double* blower, const double* bupper,
                        double* x, int* iterations);
/* The update part alone (for the time split; leaves the workspace ready to solve). */
int daqp_glue_update_only(DaqpGlue* g, const double* f, const double* blower, const double* bupper);
/* Cold start: forget the working set (deactivate_constraints + reset_daqp_workspace). */
void daqp_glue_cold(DaqpGlue* g);
void daqp_glue_settings(DaqpGlue* g, DaqpGlueSettings* s);
int daqp_glue_n_active(DaqpGlue* g);
void daqp_glue_free(DaqpGlue* g);
#ifdef __cplusplus
}
#endif
#endif
