// The corner error model of the geometry video against its own statistics:
// each corner's variance per range bin and phase, along and across its edge
// in the image, the left-right correlation,
// the autocorrelation of its Gauss-Markov components over even and uneven
// steps, and its validation of malformed models.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "hybridnav/fusion/corner_error_model.hpp"

using namespace hybridnav::fusion;

namespace {

const Eigen::Vector2d kU = Eigen::Vector2d::UnitX();  // an edge along +u: along = u, across = v

CornerErrorAxis axis(std::vector<double> sigma, std::vector<double> rho, std::vector<CornerErrorAxis::Component> c) {
  CornerErrorAxis a;
  a.sigma_px = std::move(sigma);
  a.reported_px = std::vector<double>(a.sigma_px.size(), 0.3);
  a.pair_correlation = std::move(rho);
  a.components = std::move(c);
  return a;
}

/// Two range bins (edge 2 km). Far line on the ground: along the edge mostly
/// opposite on the two sides, half of it slow (2 s); across it white, alike.
CornerErrorModel testModel() {
  CornerErrorModel m;
  m.range_edges_m = {2000.0};
  for (auto& phase : m.phases)
    for (auto& line : phase)
      for (auto& a : line) a = axis({0.1, 0.2}, {0.0, 0.0}, {});
  m.phases[1][1][0] = axis({0.5, 2.0}, {0.2, -0.8}, {{0.5, 2.0}});
  m.phases[1][1][1] = axis({0.3, 0.1}, {0.6, 0.9}, {});
  return m;
}

struct Moments {
  double n = 0, xx = 0, yy = 0, xy = 0;
  void add(double x, double y) {
    ++n;
    xx += x * x;
    yy += y * y;
    xy += x * y;
  }
  double varX() const { return xx / n; }
  double correlation() const { return xy / std::sqrt(xx * yy); }
};

}  // namespace

TEST_CASE("corner errors: variance by bin and phase, left-right correlation", "[video][noise]") {
  CornerErrorProcess p(testModel(), 7);
  Moments far_u_3km, far_v_3km, far_u_1km, air_far_u;
  for (int k = 0; k < 200000; ++k) {
    p.advance(0.1 * k);
    const auto l3 = p.error(true, 1, 0, 3000.0, kU), r3 = p.error(true, 1, 1, 3000.0, kU);
    const auto l1 = p.error(true, 1, 0, 1000.0, kU), r1 = p.error(true, 1, 1, 1000.0, kU);
    far_u_3km.add(l3.x(), r3.x());
    far_v_3km.add(l3.y(), r3.y());
    far_u_1km.add(l1.x(), r1.x());
    air_far_u.add(p.error(false, 1, 0, 3000.0, kU).x(), 0.0);
  }
  // The slow part leaves about 200000 / 40 independent samples: 2 % on a variance, 0.03 on a correlation.
  CHECK(std::sqrt(far_u_3km.varX()) == Approx(2.0).epsilon(0.03));
  CHECK(far_u_3km.correlation() == Approx(-0.8).margin(0.03));
  CHECK(std::sqrt(far_u_1km.varX()) == Approx(0.5).epsilon(0.03));
  CHECK(far_u_1km.correlation() == Approx(0.2).margin(0.03));
  CHECK(std::sqrt(far_v_3km.varX()) == Approx(0.1).epsilon(0.01));
  CHECK(far_v_3km.correlation() == Approx(0.9).margin(0.01));
  CHECK(std::sqrt(air_far_u.varX()) == Approx(0.2).epsilon(0.01));  // the air's own figures
  CHECK(testModel().reported(true, 1, 3000.0, kU)(0, 0) == Approx(0.09));
}

TEST_CASE("corner errors: autocorrelation of the Gauss-Markov part, even and uneven steps", "[video][noise]") {
  // rho(dt) = 0.5 exp(-dt / 2 s) for the far line's u on the ground; v is white.
  for (const bool uneven : {false, true}) {
    CornerErrorProcess p(testModel(), uneven ? 11 : 13);
    Moments lag_u, lag_v;
    double t = 0.0;
    p.advance(t);
    Eigen::Vector2d last = p.error(true, 1, 0, 3000.0, kU);
    for (int k = 0; k < 100000; ++k) {
      // 1 s between the samples, in one step or in ten uneven ones (the process runs on unseen).
      if (uneven) {
        for (int j = 0; j < 4; ++j) p.advance(t += 0.25);
      } else {
        p.advance(t += 1.0);
      }
      const Eigen::Vector2d e = p.error(true, 1, 0, 3000.0, kU);
      lag_u.add(last.x(), e.x());
      lag_v.add(last.y(), e.y());
      last = e;
    }
    CHECK(lag_u.correlation() == Approx(0.5 * std::exp(-0.5)).margin(0.02));
    CHECK(lag_v.correlation() == Approx(0.0).margin(0.02));
  }
}

TEST_CASE("corner errors: along and across the corner's edge in the image", "[video][noise]") {
  // An edge 30 degrees below +u (v down), given either way round.
  const Eigen::Vector2d edge(std::cos(0.5236), -std::sin(0.5236));
  const auto frame = edgeFrame(-edge);
  CHECK(frame[0].isApprox(edge));
  CHECK(frame[1].isApprox(Eigen::Vector2d(std::sin(0.5236), std::cos(0.5236))));
  CornerErrorModel m = testModel();
  m.phases[1][1][0].reported_px = {0.3, 1.2};
  m.phases[1][1][1].reported_px = {0.3, 0.05};
  const Eigen::Matrix2d R = m.reported(true, 1, 3000.0, edge);
  CHECK(edge.dot(R * edge) == Approx(1.44));
  CHECK(frame[1].dot(R * frame[1]) == Approx(0.0025));
  CHECK(edge.dot(R * frame[1]) == Approx(0.0).margin(1e-12));
  CornerErrorProcess p(m, 3);
  Moments along, across;
  for (int k = 0; k < 100000; ++k) {
    p.advance(0.5 * k);
    const Eigen::Vector2d e = p.error(true, 1, 0, 3000.0, -edge);
    along.add(e.dot(edge), 0.0);
    across.add(e.dot(frame[1]), 0.0);
  }
  CHECK(std::sqrt(along.varX()) == Approx(2.0).epsilon(0.03));
  CHECK(std::sqrt(across.varX()) == Approx(0.1).epsilon(0.02));
}

TEST_CASE("corner errors: the systematic part, towards the far end and outward, on both sides", "[video][noise]") {
  // The far line on the roll-out: its edges 10 degrees from the image rows,
  // the left one falling to the left from its far corner, the right one to
  // the right (u right, v down). `along` points to the edge's near end.
  const double c = std::cos(0.1745), s = std::sin(0.1745);
  const Eigen::Vector2d to_near_left(-c, s), to_near_right(c, s);
  const Eigen::Vector2d out_left(-s, -c), out_right(s, -c);  // up and away from the runway
  CornerErrorModel m = testModel();
  m.phases[1][1][0].mean_px = {0.0, 0.3};     // the far line seen farther
  m.phases[1][1][1].mean_px = {0.0, -0.05};  // the runway seen narrower
  CornerErrorProcess p(m, 17);
  Moments along_l, across_l, along_r, across_r;
  for (int k = 0; k < 100000; ++k) {
    p.advance(0.5 * k);
    const Eigen::Vector2d l = p.error(true, 1, 0, 3000.0, to_near_left), r = p.error(true, 1, 1, 3000.0, to_near_right);
    along_l.add(-l.dot(to_near_left), 1.0);
    across_l.add(l.dot(out_left), 1.0);
    along_r.add(-r.dot(to_near_right), 1.0);
    across_r.add(r.dot(out_right), 1.0);
  }
  // Means (xy / n with y = 1): the along part's slow 2 px leaves about 12000 independent samples.
  CHECK(along_l.xy / along_l.n == Approx(0.3).margin(0.05));
  CHECK(along_r.xy / along_r.n == Approx(0.3).margin(0.05));
  CHECK(across_l.xy / across_l.n == Approx(-0.05).margin(0.002));
  CHECK(across_r.xy / across_r.n == Approx(-0.05).margin(0.002));
  // Nearer than 2 km the mean is zero, and the random part keeps its sigma about the mean.
  CornerErrorProcess q(m, 19);
  Moments near_across;
  for (int k = 0; k < 50000; ++k) {
    q.advance(0.5 * k);
    near_across.add(q.error(true, 1, 0, 1000.0, to_near_left).dot(out_left), 1.0);
  }
  CHECK(near_across.xy / near_across.n == Approx(0.0).margin(0.006));
  // About the mean, not about zero (0.112 px with the mean in).
  CHECK(std::sqrt(across_l.varX() - std::pow(across_l.xy / across_l.n, 2)) == Approx(0.1).epsilon(0.02));
  CHECK(std::sqrt(across_l.varX()) == Approx(std::hypot(0.1, 0.05)).epsilon(0.02));
  // A near corner's `along` points to the far end: the same physical mean.
  CornerErrorModel near = testModel();
  near.phases[0][0][1].mean_px = {-0.05, -0.05};
  CornerErrorProcess n(near, 23);
  Moments near_out;
  const Eigen::Vector2d to_far_left(0.6, -0.8);
  const Eigen::Vector2d near_out_left(-0.8, -0.6);  // -(+90 deg turn of to_far_left)
  for (int k = 0; k < 50000; ++k) {
    n.advance(0.5 * k);
    near_out.add(n.error(false, 0, 0, 1500.0, to_far_left).dot(near_out_left), 1.0);
  }
  CHECK(near_out.xy / near_out.n == Approx(-0.05).margin(0.003));
}

TEST_CASE("corner errors: the same seed draws the same errors; time may not go back", "[video][noise]") {
  CornerErrorProcess a(testModel(), 5), b(testModel(), 5), c(testModel(), 6);
  a.advance(1.0);
  b.advance(1.0);
  c.advance(1.0);
  CHECK(a.error(true, 1, 1, 3000.0, kU) == b.error(true, 1, 1, 3000.0, kU));
  CHECK(a.error(true, 1, 1, 3000.0, kU) != c.error(true, 1, 1, 3000.0, kU));
  CHECK_THROWS_AS(a.advance(0.5), std::invalid_argument);
  CHECK(cornerLineSide("far_right") == std::array<int, 2>{1, 1});
  CHECK_FALSE(cornerLineSide("tower"));
}

TEST_CASE("corner errors: a malformed model names its field", "[video][noise]") {
  auto fails = [](auto edit, const std::string& field) {
    CornerErrorModel m = testModel();
    edit(m);
    try {
      m.validate();
      FAIL("accepted a malformed model: " << field);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(field));
    }
  };
  fails([](CornerErrorModel& m) { m.phases[0][1][0].sigma_px.push_back(1.0); }, "air.far.along.sigma_px");
  fails([](CornerErrorModel& m) { m.phases[1][0][1].reported_px[0] = 0.0; }, "ground.near.across.reported_px.0");
  fails([](CornerErrorModel& m) { m.phases[0][0][0].pair_correlation[1] = 1.5; }, "air.near.along.pair_correlation.1");
  fails([](CornerErrorModel& m) { m.phases[1][1][0].components.push_back({0.6, 1.0}); }, "sum of fractions");
  fails([](CornerErrorModel& m) { m.phases[0][1][1].sigma_px[0] = std::nan(""); }, "air.far.across.sigma_px.0");
  fails([](CornerErrorModel& m) { m.range_edges_m = {2000.0, 1000.0}; }, "ascending");
  fails([](CornerErrorModel& m) { m.phases[1][1][1].mean_px = {0.1}; }, "ground.far.across.mean_px");
  fails([](CornerErrorModel& m) { m.phases[1][1][1].mean_px = {0.1, std::nan("")}; }, "ground.far.across.mean_px.1");
}
