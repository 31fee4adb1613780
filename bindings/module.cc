// nanobind bindings of the CPU driver. nanobind lives only in this directory.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstring>

#include "Multiversion.h"
#include "System.h"
#include "forcechain/analysis/Percolation.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace forcechain;

namespace {

using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig>;

/// Move a vector into a NumPy array of shape (n,) that owns it.
template <class T>
nb::ndarray<nb::numpy, T> toNumpy(std::vector<T> v) {
  auto* heap = new std::vector<T>(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(heap->data(), {heap->size()}, owner);
}

template <class T>
std::vector<T> fromArray(nb::ndarray<const T, nb::ndim<1>, nb::c_contig> a) {
  return std::vector<T>(a.data(), a.data() + a.shape(0));
}

nb::dict contactsDict(const ContactList& c) {
  nb::dict d;
  d["i"] = toNumpy(c.i);
  d["j"] = toNumpy(c.j);
  d["wall_disk"] = toNumpy(c.wallDisk);
  d["fn"] = toNumpy(c.fn);
  d["ft"] = toNumpy(c.ft);
  d["overlap"] = toNumpy(c.overlap);
  d["nx"] = toNumpy(c.nx);
  d["ny"] = toNumpy(c.ny);
  d["fx"] = toNumpy(c.fx);
  d["fy"] = toNumpy(c.fy);
  return d;
}

template <class T, size_t K>
std::vector<T> arr(const T (&a)[K]) {
  return std::vector<T>(a, a + K);
}

nb::dict sampleDict(const SampleData& s) {
  nb::dict d;
  d["step"] = s.step;
  d["t"] = s.time;
  d["L"] = s.L;
  d["area"] = s.area;
  d["rho_inner"] = s.rhoInner;
  d["rho_centerline"] = s.rhoCenterline;
  d["walls"] = toNumpy(std::vector<double>{s.wallLeft, s.wallRight, s.wallBottom, s.wallTop});
  d["n_contacts"] = s.nContacts;
  d["n_wall_contacts"] = s.nWallContacts;
  d["n_rattlers"] = s.nRattlers;
  d["n_bridges"] = s.nBridges;
  d["Z"] = s.Z;
  d["Z_w"] = s.Zw;
  d["f_mean"] = s.fMean;
  d["F_star_x"] = s.FStarX;
  d["F_star_y"] = s.FStarY;
  d["Pi"] = s.Pi;
  d["Pi_walls"] = toNumpy(arr(s.PiWalls));
  d["stress"] = toNumpy(arr(s.stress));
  d["principal_stress"] = toNumpy(arr(s.principal));
  d["tau_a"] = s.tauA;
  d["pressure_stress"] = s.pressureStress;
  d["E_kin"] = s.Ekin;
  d["E_rot"] = s.Erot;
  d["E_el"] = s.Eel;
  d["E_bridge"] = s.Ebridge;
  d["max_overlap"] = s.maxOverlap;
  d["damping_number"] = s.dampingNumber;
  d["contact_number_histogram"] = toNumpy(arr(s.contactNumberHistogram));
  d["angle_histogram"] = toNumpy(arr(s.angleHistogram));
  d["f"] = toNumpy(s.f);
  return d;
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "forcechain C++ core (CPU driver)";

  nb::enum_<Integrator>(m, "Integrator")
      .value("gear", Integrator::Gear)
      .value("gear4", Integrator::Gear4)
      .value("verlet", Integrator::Verlet);
  m.def("damping_bound", &dampingBound, "integrator"_a,
        "The integrator's stability bound on the damping number dt * lambda_max (SPEC §5).");
  nb::enum_<WallMotion>(m, "WallMotion")
      .value("homothetic", WallMotion::Homothetic)
      .value("rigid", WallMotion::Rigid);

  nb::class_<ContactParams>(m, "ContactParams")
      .def(nb::init<>())
      .def_rw("kn", &ContactParams::kn)
      .def_rw("kt", &ContactParams::kt)
      .def_rw("gamma_n", &ContactParams::gammaN)
      .def_rw("gamma_t", &ContactParams::gammaT)
      .def_rw("mu", &ContactParams::mu)
      .def_prop_rw(
          "clip_normal", [](const ContactParams& p) { return p.normalFloor == 0; },
          [](ContactParams& p, bool on) { setClipNormal(p, on); })
      .def_prop_rw(
          "lever_contact", [](const ContactParams& p) { return p.leverShrink != 0; },
          [](ContactParams& p, bool on) { setLeverContact(p, on); });

  nb::class_<BridgeParams>(m, "BridgeParams")
      .def(nb::init<>())
      .def_rw("enabled", &BridgeParams::enabled)
      .def_rw("prefactor", &BridgeParams::prefactor)
      .def_rw("volume", &BridgeParams::volume)
      .def_rw("rupture", &BridgeParams::rupture)
      .def_rw("theta", &BridgeParams::theta)
      .def_rw("willett", &BridgeParams::willett);
  m.def("instruction_sets", &supportedInstructionSets,
        "The instruction-set versions of the hot loops this CPU can run, lowest first.");
  m.def("set_instruction_set", &setInstructionSet, "name"_a,
        "Run the hot loops' version for this instruction set (sse2, avx2, avx512f) from "
        "now on; False if the CPU lacks it. Same bits either way (for tests).");
  m.def("kernel_instruction_set", &kernelInstructionSet,
        "Instruction set of the contact kernel version this CPU runs.");
  m.def("threads", &engineThreads, "OpenMP threads a realization's step uses.");
  m.def("set_threads", &setEngineThreads, "n"_a, "Set the OpenMP threads of a step (bits unchanged).");
  m.def("bridge_force", [](const BridgeParams& b, double R, double s) { return bridgeForce(b, R, s); });
  m.def("bridge_radius", [](const BridgeParams& b, double ri, double rj) { return bridgeRadius(b, ri, rj); });
  m.def("bridge_energy", [](const BridgeParams& b, double R, double s) { return bridgeEnergy(b, R, s); });
  m.def("rupture_distance", [](const BridgeParams& b, double R) { return ruptureDistance(b, R); });

  nb::class_<WallParams>(m, "WallParams")
      .def(nb::init<>())
      .def_rw("enabled", &WallParams::enabled)
      .def_rw("motion", &WallParams::motion)
      .def_rw("L0", &WallParams::L0)
      .def_rw("vc", &WallParams::vc)
      .def_rw("cx", &WallParams::cx)
      .def_rw("cy", &WallParams::cy)
      .def_rw("mass", &WallParams::mass);

  nb::class_<SystemParams>(m, "SystemParams")
      .def(nb::init<>())
      .def_rw("contact", &SystemParams::contact)
      .def_rw("bridge", &SystemParams::bridge)
      .def_rw("bridge_range", &SystemParams::bridgeRange)
      .def_rw("dt", &SystemParams::dt)
      .def_rw("integrator", &SystemParams::integrator)
      .def_rw("gear_c0", &SystemParams::gearC0)
      .def_rw("skin", &SystemParams::skin)
      .def_rw("max_overlap", &SystemParams::maxOverlap)
      .def_rw("walls", &SystemParams::walls);

  nb::class_<System>(m, "System")
      .def(
          "__init__",
          [](System* self, const SystemParams& p, Array1 x, Array1 y, Array1 d, Array1 mass,
             Array1 vx, Array1 vy, Array1 w) {
            new (self) System(p, fromArray<double>(x), fromArray<double>(y),
                              fromArray<double>(d), fromArray<double>(mass),
                              fromArray<double>(vx), fromArray<double>(vy),
                              fromArray<double>(w));
          },
          "params"_a, "x"_a, "y"_a, "d"_a, "m"_a, "vx"_a, "vy"_a, "w"_a)
      .def("step", &System::step, "n"_a, nb::call_guard<nb::gil_scoped_release>(),
           "Advance n steps; returns '' or the reason of a numerical failure.")
      .def_prop_ro("size", &System::size)
      .def_prop_ro("step_count", &System::stepCount)
      .def_prop_ro("time", &System::time)
      .def_prop_ro("side", &System::side)
      .def_prop_ro("rebuild_count", &System::rebuildCount)
      .def("side_at", &System::sideAt, "t"_a)
      .def("set_wall_speed", &System::setWallSpeed, "vc"_a)
      .def_prop_ro("wall_segment", [](const System& s) {
        return nb::make_tuple(s.walls().L0, s.walls().t0, s.walls().vc);
      })
      .def("x", [](const System& s) { return toNumpy(s.x()); })
      .def("y", [](const System& s) { return toNumpy(s.y()); })
      .def("theta", [](const System& s) { return toNumpy(s.theta()); })
      .def("vx", [](const System& s) { return toNumpy(s.vx()); })
      .def("vy", [](const System& s) { return toNumpy(s.vy()); })
      .def("omega", [](const System& s) { return toNumpy(s.omega()); })
      .def("diameters", [](const System& s) { return toNumpy(s.diameters()); })
      .def("masses", [](const System& s) { return toNumpy(s.masses()); })
      .def("force_x", [](const System& s) { return toNumpy(s.forceX()); })
      .def("force_y", [](const System& s) { return toNumpy(s.forceY()); })
      .def("torque", [](const System& s) { return toNumpy(s.torque()); })
      .def("wall_x", [](const System& s) { return toNumpy(s.wallX()); })
      .def("wall_y", [](const System& s) { return toNumpy(s.wallY()); })
      .def("wall_id", [](const System& s) { return toNumpy(s.wallId()); })
      .def("wall_mask", [](const System& s) { return toNumpy(s.wallMask()); })
      .def("wall_kinematics",
           [](const System& s, double t) {
             std::vector<double> x, y, vx, vy;
             s.wallKinematics(t, x, y, vx, vy);
             return nb::make_tuple(toNumpy(x), toNumpy(y), toNumpy(vx), toNumpy(vy));
           })
      .def("contacts", [](System& s) { return contactsDict(s.contacts()); })
      .def("current_forces",
           [](System& s) {
             std::vector<double> fx, fy, tq;
             s.currentForces(fx, fy, tq);
             return nb::make_tuple(toNumpy(fx), toNumpy(fy), toNumpy(tq));
           })
      .def("sample", [](System& s) { return sampleDict(s.sample()); })
      .def("contact_network_spans", &System::contactNetworkSpans)
      .def("kinetic_energy_per_disk", &System::kineticEnergyPerDisk)
      .def("rebuild_neighbors", &System::rebuildNeighbors)
      .def("neighbor_pairs",
           [](const System& s) {
             std::vector<int> pi, pj, wi, wj;
             s.neighborPairs(pi, pj, wi, wj);
             return nb::make_tuple(toNumpy(pi), toNumpy(pj), toNumpy(wi), toNumpy(wj));
           })
      .def("state",
           [](const System& s) {
             SystemState st = s.state();
             nb::dict d;
             d["step"] = st.step;
             d["x"] = toNumpy(st.x);
             d["y"] = toNumpy(st.y);
             d["theta"] = toNumpy(st.th);
             d["vx"] = toNumpy(st.vx);
             d["vy"] = toNumpy(st.vy);
             d["omega"] = toNumpy(st.w);
             d["gear"] = toNumpy(st.gear);
             d["force"] = toNumpy(st.force);
             d["hist_i"] = toNumpy(st.histI);
             d["hist_j"] = toNumpy(st.histJ);
             d["hist_wall"] = toNumpy(st.histWall);
             d["hist_xi"] = toNumpy(st.histXi);
             d["hist_flags"] = toNumpy(st.histFlags);
             d["wall_segment"] = toNumpy(std::vector<double>{st.wallL0, st.wallT0, st.wallVc});
             d["wall_x0"] = toNumpy(st.wallX0);
             d["wall_y0"] = toNumpy(st.wallY0);
             return d;
           })
      .def("set_state", [](System& s, std::int64_t step, Array1 x, Array1 y, Array1 th,
                           Array1 vx, Array1 vy, Array1 w, Array1 gear, Array1 force,
                           nb::ndarray<const int, nb::ndim<1>, nb::c_contig> hi,
                           nb::ndarray<const int, nb::ndim<1>, nb::c_contig> hj,
                           nb::ndarray<const int, nb::ndim<1>, nb::c_contig> hw, Array1 hxi,
                           nb::ndarray<const std::uint8_t, nb::ndim<1>, nb::c_contig> hf,
                           Array1 segment, Array1 wx0, Array1 wy0) {
        SystemState st;
        st.step = step;
        st.x = fromArray<double>(x);
        st.y = fromArray<double>(y);
        st.th = fromArray<double>(th);
        st.vx = fromArray<double>(vx);
        st.vy = fromArray<double>(vy);
        st.w = fromArray<double>(w);
        st.gear = fromArray<double>(gear);
        st.force = fromArray<double>(force);
        st.histI = fromArray<int>(hi);
        st.histJ = fromArray<int>(hj);
        st.histWall = fromArray<int>(hw);
        st.histXi = fromArray<double>(hxi);
        st.histFlags = fromArray<std::uint8_t>(hf);
        if (segment.shape(0) == 3) {
          st.wallL0 = segment.data()[0];
          st.wallT0 = segment.data()[1];
          st.wallVc = segment.data()[2];
        }
        st.wallX0 = fromArray<double>(wx0);
        st.wallY0 = fromArray<double>(wy0);
        s.setState(st);
      });

  m.def(
      "percolation_thresholds",
      [](Array1 f, nb::ndarray<const int, nb::ndim<1>, nb::c_contig> ci,
         nb::ndarray<const int, nb::ndim<1>, nb::c_contig> cj,
         nb::ndarray<const std::uint8_t, nb::ndim<1>, nb::c_contig> touch, double fMean) {
        Thresholds t = percolationThresholds(fromArray<double>(f), fromArray<int>(ci),
                                             fromArray<int>(cj), fromArray<std::uint8_t>(touch),
                                             fMean);
        return nb::make_tuple(t.x, t.y);
      },
      "f"_a, "ci"_a, "cj"_a, "wall_touch"_a, "f_mean"_a,
      "Exact thresholds (F*_x, F*_y) in units of f_mean; -1 where nothing spans.");
}
