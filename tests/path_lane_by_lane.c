/* hofa_path_jets compiled lane by lane (HOFA_PATH_NO_VECTOR), for test_path to compare with the
   vector form that GCC and Clang otherwise compile: the same operations, so the same bits. */
#define HOFA_PATH_NO_VECTOR
#include "hofa/law/path.h"

void path_jets_lane_by_lane(const hofa_path* path, double t, double* r);
void path_jets_lane_by_lane(const hofa_path* path, double t, double* r) { hofa_path_jets(path, t, r); }
