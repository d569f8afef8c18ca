/* A library shipped only as C sources (Resources/C-Sources next to Resources/Library), whose
   state lives in a static variable that several external functions share
   (test_external_c.cpp). */
static int ext_seed = 0;

void ext_set_seed(int seed) { ext_seed = seed; }

double ext_seed_times(double x) { return ext_seed * x; }

/* An external object: a gain, counted while it lives. */
#include <stdlib.h>
typedef struct {
  double gain;
} ExtGain;
static int ext_live = 0;

void* ext_gain_new(double gain) {
  ExtGain* g = (ExtGain*)malloc(sizeof *g);
  g->gain = gain;
  ++ext_live;
  return g;
}

void ext_gain_free(void* g) {
  if (!g) return;
  free(g);
  --ext_live;
}

double ext_gain_apply(void* g, double x) { return ((ExtGain*)g)->gain * x; }

int ext_live_gains(int unused) { return ext_live + 0 * unused; }
