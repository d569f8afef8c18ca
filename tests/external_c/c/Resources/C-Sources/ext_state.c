/* A library shipped only as C sources (Resources/C-Sources next to Resources/Library), whose
   state lives in a static variable that several external functions share
   (test_external_c.cpp). */
static int ext_seed = 0;

void ext_set_seed(int seed) { ext_seed = seed; }

double ext_seed_times(double x) { return ext_seed * x; }
