#include "daqp_glue.h"

#include <stdlib.h>
#include <string.h>

#include "daqp/api.h"
#include "daqp/utils.h"

struct DaqpGlue {
  DAQPProblem qp;
  DAQPWorkspace work;
  DAQPSettings settings;
  DAQPResult res;
  double* H;
  double* A;
  int* sense;
  double* lam;
};

DaqpGlue* daqp_glue_create(int n, int ms, int mA, const double* H, const double* A, const double* f,
                           const double* blower, const double* bupper, int* setup_flag) {
  DaqpGlue* g = (DaqpGlue*)calloc(1, sizeof(DaqpGlue));
  const int m = ms + mA;
  g->H = (double*)malloc(sizeof(double) * (size_t)(n * n));
  memcpy(g->H, H, sizeof(double) * (size_t)(n * n));
  g->A = (double*)malloc(sizeof(double) * (size_t)(mA > 0 ? mA * n : 1));
  if (mA > 0) memcpy(g->A, A, sizeof(double) * (size_t)(mA * n));
  g->sense = (int*)calloc((size_t)m, sizeof(int)); /* all ordinary inequalities */
  g->qp.n = n;
  g->qp.m = m;
  g->qp.ms = ms;
  g->qp.H = g->H;
  g->qp.f = (double*)f;
  g->qp.A = g->A;
  g->qp.bupper = (double*)bupper;
  g->qp.blower = (double*)blower;
  g->qp.sense = g->sense;
  daqp_default_settings(&g->settings);
  { /* optional overrides, for sensitivity checks only (defaults otherwise) */
    const char* e;
    if ((e = getenv("DAQP_PIVOT_TOL"))) g->settings.pivot_tol = atof(e);
    if ((e = getenv("DAQP_ZERO_TOL"))) g->settings.zero_tol = atof(e);
    if ((e = getenv("DAQP_PRIMAL_TOL"))) g->settings.primal_tol = atof(e);
  }
  g->work.settings = &g->settings; /* caller-owned settings (not freed by DAQP) */
  g->work.bnb = NULL;
  *setup_flag = setup_daqp(&g->qp, &g->work, NULL);
  if (*setup_flag < 0) return NULL;
  g->res.x = NULL;
  g->res.lam = NULL;
  return g;
}

void daqp_glue_settings(DaqpGlue* g, DaqpGlueSettings* s) {
  s->primal_tol = g->settings.primal_tol;
  s->dual_tol = g->settings.dual_tol;
  s->zero_tol = g->settings.zero_tol;
  s->pivot_tol = g->settings.pivot_tol;
  s->progress_tol = g->settings.progress_tol;
  s->fval_bound = g->settings.fval_bound;
  s->cycle_tol = g->settings.cycle_tol;
  s->iter_limit = g->settings.iter_limit;
}

int daqp_glue_solve_one(DaqpGlue* g, const double* f, const double* blower, const double* bupper,
                        double* x, int* iterations) {
  g->qp.f = (double*)f;
  g->qp.blower = (double*)blower;
  g->qp.bupper = (double*)bupper;
  const int uf = update_ldp(UPDATE_v + UPDATE_d, &g->work);
  if (uf < 0) return uf;
  g->res.x = x;
  daqp_solve(&g->res, &g->work);
  *iterations = g->res.iter;
  return g->res.exitflag;
}

int daqp_glue_update_only(DaqpGlue* g, const double* f, const double* blower,
                          const double* bupper) {
  g->qp.f = (double*)f;
  g->qp.blower = (double*)blower;
  g->qp.bupper = (double*)bupper;
  return update_ldp(UPDATE_v + UPDATE_d, &g->work);
}

void daqp_glue_cold(DaqpGlue* g) {
  deactivate_constraints(&g->work);
  reset_daqp_workspace(&g->work);
}

int daqp_glue_n_active(DaqpGlue* g) { return g->work.n_active; }

void daqp_glue_free(DaqpGlue* g) {
  if (!g) return;
  g->work.settings = NULL;
  free_daqp_workspace(&g->work);
  free_daqp_ldp(&g->work);
  free(g->H);
  free(g->A);
  free(g->sense);
  free(g);
}
