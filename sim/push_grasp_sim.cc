#include "sim/push_grasp_sim.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "core/first_contact.h"
#include "core/polygon.h"
#include "sim/convex_pieces.h"

namespace tolgrasp::sim {
namespace {

double DiameterOf(const std::vector<Vec2>& v) {
  double d = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) d = std::max(d, (v[i] - v[j]).norm());
  }
  return d;
}

bool InsidePolygon(const std::vector<Vec2>& v, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y() > p.y()) != (v[j].y() > p.y()) &&
        p.x() < (v[j].x() - v[i].x()) * (p.y() - v[i].y()) / (v[j].y() - v[i].y()) + v[i].x()) {
      in = !in;
    }
  }
  return in;
}

double DistanceToBoundary(const std::vector<Vec2>& v, const Vec2& p) {
  double best = 1e300;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    const Vec2 e = b - a;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * e - p).norm());
  }
  return best;
}

// Second moments of the polygon's area about point c: {int x^2, int y^2, int xy} dA.
void SecondMoments(const std::vector<Vec2>& v, const Vec2& c, double* ixx_x2, double* iyy_y2,
                   double* ixy) {
  double sx2 = 0, sy2 = 0, sxy = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i] - c;
    const Vec2 b = v[(i + 1) % v.size()] - c;
    const double cr = Cross(a, b);
    sx2 += cr * (a.x() * a.x() + a.x() * b.x() + b.x() * b.x());
    sy2 += cr * (a.y() * a.y() + a.y() * b.y() + b.y() * b.y());
    sxy += cr * (a.x() * b.y() + 2 * a.x() * a.y() + 2 * b.x() * b.y() + b.x() * a.y());
  }
  *ixx_x2 = sx2 / 12;
  *iyy_y2 = sy2 / 12;
  *ixy = sxy / 24;
}

// The outline with its sharp convex vertices (interior angle below 60 degrees) cut by a
// chamfer `cut` long along each edge (at most a quarter of the edge); SimOptions.vertex_chamfer.
std::vector<Vec2> ChamferSharpVertices(const std::vector<Vec2>& v, double cut) {
  std::vector<Vec2> out;
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = v[(i + n - 1) % n];
    const Vec2& c = v[i];
    const Vec2& q = v[(i + 1) % n];
    const Vec2 e1 = p - c, e2 = q - c;
    const double cosang = e1.dot(e2) / (e1.norm() * e2.norm());
    const bool convex = Cross(c - p, q - c) > 0;
    if (cut > 0 && convex && cosang > 0.5) {
      out.push_back(c + std::min(cut, 0.25 * e1.norm()) * e1.normalized());
      out.push_back(c + std::min(cut, 0.25 * e2.norm()) * e2.normalized());
    } else {
      out.push_back(c);
    }
  }
  return out;
}

struct Layout {
  double scale = 1;       // m per part unit
  double diameter = 1;    // part units
  Vec2 corner0_P;         // jaw 1's corner at the start, part units
  double opening_m = 0;   // jaw 2's initial distance from jaw 1's face
  double travel_to_contact = 0;  // part units from the start to f_C's contact
  bool contact = false;
};

Layout MakeLayout(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper,
                  const SimOptions& o) {
  Layout l;
  l.diameter = DiameterOf(part.v_P);
  l.scale = o.part_size_m / l.diameter;
  const FirstContact fc = FindFirstContact(part.v_P, grasp, gripper.width);
  l.contact = fc.kind != FirstContact::Kind::kNone;
  const double gap0 = 0.01 * l.diameter;
  const double travel = l.contact ? fc.travel : 0.0;
  l.corner0_P = grasp.p_P + (travel - gap0) * grasp.a_P;
  l.travel_to_contact = gap0;
  l.opening_m = 1.3 * l.diameter * l.scale;
  return l;
}

std::string BuildMjcf(const PerturbedPart& original, const Grasp& grasp, const Gripper& gripper,
                      const SimOptions& o, const Layout& l) {
  PerturbedPart part = original;
  if (o.vertex_chamfer > 0) part.v_P = ChamferSharpVertices(part.v_P, o.vertex_chamfer * l.diameter);
  const double s = l.scale;
  const double T = o.thickness_m;
  std::ostringstream x;
  x.precision(12);
  x << "<mujoco model=\"tolgrasp_push_grasp\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << o.timestep << "\" gravity=\"0 0 -9.81\" cone=\""
    << (o.pyramidal_cone ? "pyramidal" : "elliptic") << "\""
    << " impratio=\"" << o.impratio << "\" noslip_iterations=\"" << o.noslip_iterations
    << "\" iterations=\"50\" tolerance=\"1e-8\"/>\n"
    << "  <size njmax=\"2000\" nconmax=\"600\"/>\n"
    << "  <default><geom condim=\"3\" solref=\"" << o.solref_steps * o.timestep
    << " 1\" solimp=\"0.99 0.999 0.0005\"/></default>\n";
  // Convex pieces of the outline as meshes (the compiler takes their convex hull).
  const auto pieces = ConvexPieces(part.v_P);
  x << "  <asset>\n";
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    x << "    <mesh name=\"piece" << k << "\" vertex=\"";
    for (const Vec2& p : pieces[k]) x << p.x() * s << " " << p.y() * s << " 0 ";
    for (const Vec2& p : pieces[k]) x << p.x() * s << " " << p.y() * s << " " << T << " ";
    x << "\"/>\n";
  }
  x << "  </asset>\n  <worldbody>\n"
    << "    <geom name=\"table\" type=\"plane\" size=\"5 5 0.1\" contype=\"1\" conaffinity=\"0\""
    << " friction=\"0 0 0\"/>\n";
  // Part.
  const Vec2 centroid = AreaCentroid(part.v_P);
  const double area = SignedArea(part.v_P);
  double mx2 = 0, my2 = 0, mxy = 0;
  SecondMoments(part.v_P, centroid, &mx2, &my2, &mxy);
  const double m = o.mass_kg;
  const double k = m / area * s * s;  // (kg / part-unit^2 of area) x m^2 per part-unit^2
  const double ixx = k * my2 + m * T * T / 12;
  const double iyy = k * mx2 + m * T * T / 12;
  const double izz = k * (mx2 + my2);
  const double ixy = -k * mxy;
  x << "    <body name=\"part\" pos=\"0 0 0\">\n      <freejoint name=\"part_free\"/>\n"
    << "      <inertial pos=\"" << part.p_PC.x() * s << " " << part.p_PC.y() * s << " " << T / 2
    << "\" mass=\"" << m << "\" fullinertia=\"" << ixx << " " << iyy << " " << izz << " " << ixy
    << " 0 0\"/>\n";
  for (std::size_t k2 = 0; k2 < pieces.size(); ++k2) {
    x << "      <geom name=\"piece" << k2 << "\" type=\"mesh\" mesh=\"piece" << k2
      << "\" contype=\"0\" conaffinity=\"2\" friction=\"0 0 0\"/>\n";
  }
  // Support spheres: cell centres of a grid inside the outline.
  const double r = 0.001;
  Vec2 lo = part.v_P[0], hi = part.v_P[0];
  for (const Vec2& p : part.v_P) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  const double cell = std::sqrt(area / (o.support_grid * o.support_grid));
  int supports = 0;
  for (double yy = lo.y() + cell / 2; yy < hi.y(); yy += cell) {
    for (double xx = lo.x() + cell / 2; xx < hi.x(); xx += cell) {
      const Vec2 p(xx, yy);
      if (!InsidePolygon(part.v_P, p) || DistanceToBoundary(part.v_P, p) * s < r) continue;
      x << "      <geom type=\"sphere\" size=\"" << r << "\" pos=\"" << xx * s << " " << yy * s
        << " " << r << "\" contype=\"0\" conaffinity=\"1\" friction=\"" << o.mu_support
        << " 0 0\"/>\n";
      ++supports;
    }
  }
  if (supports < 3) {
    // A very thin part: supports along its vertices pulled towards C.
    for (const Vec2& v : part.v_P) {
      const Vec2 p = v + 0.05 * (part.p_PC - v);
      x << "      <geom type=\"sphere\" size=\"" << r << "\" pos=\"" << p.x() * s << " "
        << p.y() * s << " " << r << "\" contype=\"0\" conaffinity=\"1\" friction=\""
        << o.mu_support << " 0 0\"/>\n";
    }
  }
  x << "    </body>\n";
  // Gripper: x along a, y = LeftPerp(a); jaw extends to side * y.
  const double ang = std::atan2(grasp.a_P.y(), grasp.a_P.x());
  const double w = gripper.width * s;
  const double jt = 0.005;
  const double zc = 0.5 * (o.jaw_z_lo_m + o.jaw_z_hi_m), hz = 0.5 * (o.jaw_z_hi_m - o.jaw_z_lo_m);
  const double seg = w / o.segments;
  const double mu = std::max(gripper.mu, 0.0);
  x << "    <body name=\"gripper\" mocap=\"true\" pos=\"" << l.corner0_P.x() * s << " "
    << l.corner0_P.y() * s << " 0\" quat=\"" << std::cos(ang / 2) << " 0 0 "
    << std::sin(ang / 2) << "\">\n";
  // SimOptions.capsule_jaw (a probe): collinear capsules of radius hz whose union is one smooth
  // rounded bar over [0, w] (no seams for a sliding vertex to catch on), face at x = 0.
  const auto capsule = [&](const char* name, int i, double x_axis) {
    const double y0 = i == 0 ? hz : i * seg, y1 = i + 1 == o.segments ? w - hz : (i + 1) * seg;
    x << "<geom name=\"" << name << i << "\" type=\"capsule\" size=\"" << hz << "\" fromto=\""
      << x_axis << " " << grasp.side * y0 << " " << zc << " " << x_axis << " " << grasp.side * y1
      << " " << zc << "\" contype=\"2\" conaffinity=\"0\" friction=\"" << mu << " 0 0\"/>\n";
  };
  for (int i = 0; i < o.segments; ++i) {
    if (o.capsule_jaw) {
      capsule("jaw1_", i, -hz);
      continue;
    }
    x << "      <geom name=\"jaw1_" << i << "\" type=\"box\" size=\"" << jt / 2 << " " << seg / 2
      << " " << hz << "\" pos=\"" << -jt / 2 << " " << grasp.side * (i + 0.5) * seg << " " << zc
      << "\" contype=\"2\" conaffinity=\"0\" friction=\"" << mu << " 0 0\"/>\n";
  }
  const double damping = o.squeeze_force / o.close_speed;
  x << "      <body name=\"jaw2\" pos=\"" << l.opening_m << " 0 0\">\n"
    << "        <inertial pos=\"0 0 0\" mass=\"0.5\" diaginertia=\"1e-4 1e-4 1e-4\"/>\n"
    << "        <joint name=\"jaw2\" type=\"slide\" axis=\"-1 0 0\" limited=\"true\" range=\"0 "
    << l.opening_m << "\" damping=\"" << damping << "\"/>\n";
  for (int i = 0; i < o.segments; ++i) {
    if (o.capsule_jaw) {
      capsule("jaw2_", i, hz);
      continue;
    }
    x << "        <geom name=\"jaw2_" << i << "\" type=\"box\" size=\"" << jt / 2 << " "
      << seg / 2 << " " << hz << "\" pos=\"" << jt / 2 << " " << grasp.side * (i + 0.5) * seg
      << " " << zc << "\" contype=\"2\" conaffinity=\"0\" friction=\"" << mu << " 0 0\"/>\n";
  }
  x << "      </body>\n    </body>\n  </worldbody>\n"
    << "  <actuator><motor name=\"squeeze\" joint=\"jaw2\" gear=\"1\" ctrllimited=\"true\""
    << " ctrlrange=\"0 " << 10 * o.squeeze_force << "\"/></actuator>\n</mujoco>\n";
  return x.str();
}

std::mutex& LoadMutex() {
  static std::mutex mutex;
  return mutex;
}

struct ModelDeleter { void operator()(mjModel* m) const { mj_deleteModel(m); } };
struct DataDeleter { void operator()(mjData* d) const { mj_deleteData(d); } };

mjModel* LoadFromString(const std::string& xml) {
  std::lock_guard<std::mutex> lock(LoadMutex());
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "push_grasp.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("mujoco: cannot make a VFS file");
  }
  const int index = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw std::runtime_error(std::string("mujoco: ") + error);
  return m;
}

}  // namespace

std::string PushGraspMjcf(const PerturbedPart& part, const Grasp& grasp, const Gripper& gripper,
                          const SimOptions& options) {
  return BuildMjcf(part, grasp, gripper, options, MakeLayout(part, grasp, gripper, options));
}

SimOutcome SimulatePushGrasp(const PerturbedPart& part, const Grasp& grasp,
                             const Gripper& gripper, const SimOptions& o) {
  const Layout l = MakeLayout(part, grasp, gripper, o);
  SimOutcome out;
  out.a_P = grasp.a_P;
  out.corner_start_P = l.corner0_P;
  out.side = grasp.side;
  out.width = gripper.width;
  out.scale = l.scale;
  if (!l.contact) {
    out.reason = "no_contact";
    return out;
  }
  std::unique_ptr<mjModel, ModelDeleter> model(LoadFromString(BuildMjcf(part, grasp, gripper, o, l)));
  mjModel* m = model.get();
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  mjData* d = data.get();

  const double s = l.scale;
  const double D = l.diameter;
  const int part_body = mj_name2id(m, mjOBJ_BODY, "part");
  const int gripper_body = mj_name2id(m, mjOBJ_BODY, "gripper");
  const int jaw2_body = mj_name2id(m, mjOBJ_BODY, "jaw2");
  const int jaw2_joint = mj_name2id(m, mjOBJ_JOINT, "jaw2");
  const int table = mj_name2id(m, mjOBJ_GEOM, "table");
  const int q2 = m->jnt_qposadr[jaw2_joint];
  const int v2 = m->jnt_dofadr[jaw2_joint];
  const int mocap = m->body_mocapid[gripper_body];
  const Vec2 a = grasp.a_P;
  const Vec2 start_m = l.corner0_P * s;

  auto pose = [&](Vec2* p, double* theta) {
    const mjtNum* q = d->qpos;  // free joint first: x y z qw qx qy qz
    *p = Vec2(q[0], q[1]) / s;
    *theta = 2 * std::atan2(q[6], q[3]);
  };
  double travel_m = 0;
  auto record = [&](int phase) {
    SimSample sample;
    sample.time = d->time;
    sample.phase = phase;
    pose(&sample.p, &sample.theta);
    sample.gripper_travel = travel_m / s;
    sample.jaw2_opening = (l.opening_m - d->qpos[q2]) / s;
    out.trajectory.push_back(sample);
  };
  auto finite = [&] {
    for (int i = 0; i < m->nq; ++i) {
      if (!std::isfinite(d->qpos[i])) return false;
    }
    return true;
  };
  auto corner_in_part = [&] {
    Vec2 p;
    double th;
    pose(&p, &th);
    const Vec2 g = Vec2(d->mocap_pos[3 * mocap], d->mocap_pos[3 * mocap + 1]) / s - p;
    const double c = std::cos(th), sn = std::sin(th);
    return Vec2(c * g.x() + sn * g.y(), -sn * g.x() + c * g.y());
  };
  auto touches = [&](int body) {
    for (int i = 0; i < d->ncon; ++i) {
      const int b1 = m->geom_bodyid[d->contact[i].geom1];
      const int b2 = m->geom_bodyid[d->contact[i].geom2];
      if ((b1 == part_body && b2 == body) || (b2 == part_body && b1 == body)) return true;
    }
    return false;
  };
  // Part vertices in the gripper frame (part units), for displacement checks.
  auto vertices_in_gripper = [&] {
    Vec2 p;
    double th;
    pose(&p, &th);
    const double c = std::cos(th), sn = std::sin(th);
    const Vec2 g = Vec2(d->mocap_pos[3 * mocap], d->mocap_pos[3 * mocap + 1]) / s;
    std::vector<Vec2> v;
    for (const Vec2& x : part.v_P) {
      const Vec2 w = Vec2(c * x.x() - sn * x.y(), sn * x.x() + c * x.y()) + p - g;
      v.emplace_back(w.dot(a), w.dot(LeftPerp(a)));
    }
    return v;
  };

  mj_forward(m, d);
  // Settle on the table.
  const int settle_steps = static_cast<int>(0.05 / o.timestep);
  for (int i = 0; i < settle_steps; ++i) mj_step(m, d);
  Vec2 p0;
  double theta0;
  pose(&p0, &theta0);

  // Phase 1: push.
  std::vector<std::pair<double, double>> history;  // (travel after contact, theta)
  const double max_travel = (l.travel_to_contact + o.max_push_diameters * D) * s;
  const double settle_travel = o.settle_diameters * D * s;
  const double min_travel = (l.travel_to_contact + 0.1 * D) * s;
  int step = 0;
  bool settled = false;
  bool contacted = false;
  while (travel_m < max_travel) {
    travel_m += o.push_speed * o.timestep;
    d->mocap_pos[3 * mocap] = start_m.x() + travel_m * a.x();
    d->mocap_pos[3 * mocap + 1] = start_m.y() + travel_m * a.y();
    mj_step(m, d);
    if (!finite()) {
      out.reason = "unstable";
      return out;
    }
    Vec2 p;
    double th;
    pose(&p, &th);
    history.emplace_back(travel_m, th);
    if (!contacted && touches(gripper_body)) {
      contacted = true;
      out.corner_at_contact_P = corner_in_part();
    }
    if (++step % o.record_every == 0) record(1);
    if (travel_m > min_travel) {
      const auto it = std::lower_bound(history.begin(), history.end(),
                                       std::make_pair(travel_m - settle_travel, -1e300));
      if (it != history.end() && std::abs(th - it->second) < o.settle_angle &&
          travel_m - it->first > 0.9 * settle_travel) {
        settled = true;
        break;
      }
    }
  }
  {
    Vec2 p;
    double th;
    pose(&p, &th);
    out.push_rotation = th - theta0;
    out.push_travel = travel_m / s - l.travel_to_contact;
    out.corner_at_end_P = corner_in_part();
    if (!contacted) out.corner_at_contact_P = out.corner_at_end_P;
  }
  record(1);

  // Phase 2: jaw 2 placed just beyond the part (free-space motion, no physics lost), then
  // closes with the squeeze force.
  {
    double far = 0;
    for (const Vec2& v : vertices_in_gripper()) far = std::max(far, v.x());
    const double q = std::clamp(l.opening_m - (far * s + 0.01 * D * s), 0.0, l.opening_m);
    d->qpos[q2] = q;
    d->qvel[v2] = 0;
    mj_forward(m, d);
  }
  d->ctrl[0] = o.squeeze_force;
  const std::vector<Vec2> before_close = vertices_in_gripper();
  const double close_time = 1.3 * D * s / o.close_speed + 0.5;
  int still = 0;
  const int still_needed = static_cast<int>(0.1 / o.timestep);
  for (double t = 0; t < close_time; t += o.timestep) {
    mj_step(m, d);
    if (!finite()) {
      out.reason = "unstable";
      return out;
    }
    if (++step % o.record_every == 0) record(2);
    still = std::abs(d->qvel[v2]) < 1e-3 * o.close_speed ? still + 1 : 0;
    if (still >= still_needed) break;
  }
  record(2);
  out.close_shift = vertices_in_gripper()[0].y() - before_close[0].y();
  const double gap = (l.opening_m - d->qpos[q2]) / s;
  if (gap < o.min_gap * D) {
    out.reason = "squeezed_out";
    return out;
  }
  if (!touches(gripper_body)) {
    out.reason = "jaw1_lost";
    return out;
  }
  if (!touches(jaw2_body)) {
    out.reason = "jaw2_lost";
    return out;
  }

  // Phase 3: hold. No gravity, no table; test wrenches one at a time.
  m->opt.gravity[2] = 0;
  m->geom_contype[table] = 0;
  m->geom_conaffinity[table] = 0;
  auto run = [&](double seconds) {
    for (double t = 0; t < seconds; t += o.timestep) {
      mj_step(m, d);
      if (++step % o.record_every == 0) record(3);
    }
  };
  run(0.05);
  const std::vector<Vec2> ref = vertices_in_gripper();
  // Each test starts from this settled state (restored below), so creep under the small test
  // does not carry into the standard one.
  std::unique_ptr<mjData, DataDeleter> squeezed_state(mj_makeData(m));
  mj_copyData(squeezed_state.get(), m, d);
  const double mu = std::max(gripper.mu, 0.0);
  const double F = o.squeeze_force;
  const Vec2 u = LeftPerp(a);
  // The small test (small_test_scale x the standard wrenches) first, then the standard one;
  // each from the same settled state (mj_copyData) and measured against its pose.
  struct Wrench { Vec2 f; double tz; };
  const auto test = [&](double scale, double* worst) {
    const double ft = scale * o.test_force * mu * F, fn = scale * o.test_force * F;
    const double tz = scale * o.test_torque * mu * F * gap * s;
    const Wrench wrenches[] = {{ft * u, 0}, {-ft * u, 0}, {-fn * a, 0}, {fn * a, 0},
                               {Vec2::Zero(), tz}, {Vec2::Zero(), -tz}};
    *worst = 0;
    const double time_now = d->time;  // the recorded trajectory's time stays monotonic
    mj_copyData(d, m, squeezed_state.get());
    d->time = time_now;
    for (const Wrench& wr : wrenches) {
      mjtNum* x = d->xfrc_applied + 6 * part_body;
      x[0] = wr.f.x();
      x[1] = wr.f.y();
      x[5] = wr.tz;
      run(0.1);
      if (!finite()) return false;
      const std::vector<Vec2> now = vertices_in_gripper();
      for (std::size_t i = 0; i < now.size(); ++i) *worst = std::max(*worst, (now[i] - ref[i]).norm());
      x[0] = x[1] = x[5] = 0;
      run(0.02);
    }
    return true;
  };
  double worst_small = 0, worst = 0;
  if (!test(o.small_test_scale, &worst_small)) {
    out.reason = "unstable";
    return out;
  }
  out.test_displacement_small = worst_small;
  out.held_small_wrench = worst_small <= o.hold_tolerance * D && touches(gripper_body) && touches(jaw2_body);
  if (!test(1.0, &worst)) {
    out.reason = "unstable";
    return out;
  }
  record(3);
  out.test_displacement = worst;
  if (worst > o.hold_tolerance * D) {
    out.reason = "moved_under_test";
    return out;
  }
  if (!touches(gripper_body) || !touches(jaw2_body)) {
    out.reason = !touches(gripper_body) ? "jaw1_lost" : "jaw2_lost";
    return out;
  }
  out.success = true;
  out.reason = settled ? "held" : "held_push_not_settled";
  return out;
}

}  // namespace tolgrasp::sim
