// hofa_add_controller() inside this repository: the seed law derived at build time (not the
// committed copy) compiles and equals the hand-written exact law.
#include <planar_quadrotor/planar_quadrotor.h>

#include "handwritten/planar_quadrotor_laws.h"
#include "test_util.h"

TEST(AddController, BuildTimeDerivedLawIsTheHandWrittenOne) {
  namespace pq = planar_quadrotor;
  hofa_test::RandomPoints random;
  hofa_test::Comparison compare;
  for (int i = 0; i < 100; ++i) {
    pq::State s;
    for (int j = 0; j < s.size(); ++j) s[j] = random.uniform(-1, 1);
    pq::ReferenceJets r;
    for (int j = 0; j < r.size(); ++j) r.data()[j] = random.uniform(-1, 1);
    const pq::Input u = pq::exact_law(s, r, pq::default_parameters(), pq::default_gains());
    const auto expected = handwritten::exact_law(s, r, pq::default_gains(), 9.8);
    compare.relative(u[0], expected.u1, i);
    compare.relative(u[1], expected.u2, i);
  }
  compare.expect_at_most(1e-12);
}
