// nanobind bindings of the CPU driver. nanobind lives only in this directory.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cstring>
#include <type_traits>

#include "Multiversion.h"
#include "System.h"
#include "forcechain/neighbor/RebuildCriterion.h"
#include "forcechain/host/Percolation.h"
#include "driver/Driver.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace forcechain;

namespace {

using Array1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig>;

/// Move a vector into a NumPy array of shape (n,) that owns it.
template <class T, class A>
nb::ndarray<nb::numpy, T> toNumpy(std::vector<T, A> v) {
  using V = std::vector<T, A>;
  auto* heap = new V(std::move(v));
  nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<V*>(p); });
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

/// The sample's observables by name (the names: src/forcechain/observables.py).
nb::dict sampleDict(const SampleData& s) {
  nb::dict d;
  for (const auto& [name, value] : s.scalars) d[name] = value;
  for (const auto& [name, values] : s.vectors) d[name] = toNumpy(values);
  return d;
}

template <class T>
using In = nb::ndarray<const T, nb::ndim<1>, nb::c_contig>;

/// A read-write NumPy property of State: copies in and out, shape (n,).
/// The names of State's arrays, in the order they are bound (State.ARRAYS).
std::vector<std::string> g_stateArrays;

template <class T>
void arrayProperty(nb::class_<SystemState>& cls, const char* name, std::vector<T> SystemState::*field,
                   const char* doc) {
  g_stateArrays.push_back(name);
  cls.def_prop_rw(
      name, [field](const SystemState& st) { return toNumpy(st.*field); },
      [field](SystemState& st, In<T> a) { st.*field = fromArray<T>(a); },
      nb::for_getter(nb::rv_policy::automatic), nb::for_setter(doc));
}

}  // namespace

/// Binds the members of the driver interface (driver/Driver.h) of driver class D, the
/// names src/forcechain/driver.py declares: one binding for every driver.
template <class D>
void bindDriver(nb::class_<D>& c) {
  static_assert(std::is_base_of_v<Driver, D>, "a driver implements driver/Driver.h");
  auto array = [](std::vector<Real> (Driver::*get)() const) {
    return [get](const D& s) { return toNumpy((s.*get)()); };
  };
  c.def("step", &D::step, "n"_a, nb::call_guard<nb::gil_scoped_release>(),
        "Advance n steps; returns '' or the reason of a numerical failure.")
      .def_prop_ro("size", &D::size)
      .def_prop_ro("step_count", &D::stepCount)
      .def_prop_ro("time", &D::time)
      .def_prop_ro("side", &D::side)
      .def("side_at", &D::sideAt, "t"_a)
      .def("set_wall_speed", &D::setWallSpeed, "vc"_a)
      .def_prop_ro("wall_segment",
                   [](const D& s) {
                     const WallSegment w = s.wallSegment();
                     return nb::make_tuple(w.L0, w.t0, w.vc);
                   })
      .def("wall_x", array(&Driver::wallX))
      .def("wall_y", array(&Driver::wallY))
      .def("wall_id", [](const D& s) { return toNumpy(s.wallId()); })
      .def("x", array(&Driver::x))
      .def("y", array(&Driver::y))
      .def("theta", array(&Driver::theta))
      .def("vx", array(&Driver::vx))
      .def("vy", array(&Driver::vy))
      .def("omega", array(&Driver::omega))
      .def("diameters", array(&Driver::diameters))
      .def("masses", array(&Driver::masses))
      .def("force_x", array(&Driver::forceX))
      .def("force_y", array(&Driver::forceY))
      .def("current_forces",
           [](D& s) {
             std::vector<double> fx, fy, tq;
             s.currentForces(fx, fy, tq);
             return nb::make_tuple(toNumpy(fx), toNumpy(fy), toNumpy(tq));
           })
      .def(
          "move_disks",
          [](D& s, Array1 x, Array1 y, Array1 vx, Array1 vy, Array1 w) {
            s.moveDisks(fromArray<double>(x), fromArray<double>(y), fromArray<double>(vx),
                        fromArray<double>(vy), fromArray<double>(w));
          },
          "x"_a, "y"_a, "vx"_a, "vy"_a, "w"_a,
          "New positions [d], velocities [d / tau_c], angular velocities [1 / tau_c], "
          "shape (N,) each; the contact history is kept.")
      .def("contacts", [](D& s) { return contactsDict(s.contacts()); })
      .def("sample", [](D& s) { return sampleDict(s.sample()); })
      .def(
          "relaxation_state",
          [](D& s) {
            const RelaxationState r = s.relaxationState();
            return nb::make_tuple(r.spans, r.kineticEnergy, r.elasticEnergy, r.contacts,
                                  r.contactDigest);
          },
          "(spans, kinetic energy of the non-rattlers [m d^2 / tau_c^2], elastic energy "
          "[m d^2 / tau_c^2], touching pairs, digest of the set of touching pairs)")
      .def("kinetic_energy_per_disk", &D::kineticEnergyPerDisk)
      .def("wall_pressure", &D::wallPressure,
           "Mean pressure of the four walls [m / tau_c^2] (the sample's Pi); NaN without walls.")
      .def("minimize", &D::minimize, "params"_a, nb::call_guard<nb::gil_scoped_release>(),
           "FIRE energy minimisation with the walls as they are (a FireParams); a FireResult.")
      .def("state", &D::state, "The full state (a State).")
      .def("set_state", &D::setState, "state"_a,
           "Continue from a State. One saved by another integrator (or without its arrays) "
           "starts this integrator afresh from the positions, velocities and forces.")
      .def_prop_ro("skin", &D::skin, "the current Verlet list's skin [d]")
      .def("resume_skin", &D::resumeSkin, "skin"_a,
           "An adaptive skin continues from this one [d] (a checkpoint's).");
}

NB_MODULE(_core, m) {
  m.doc() = "forcechain C++ core (CPU driver)";

  nb::enum_<Integrator>(m, "Integrator")
      .value("gear", Integrator::Gear)
      .value("gear4", Integrator::Gear4)
      .value("verlet", Integrator::Verlet)
      .value("overdamped", Integrator::Overdamped);
  m.def("damping_bound", &dampingBound, "integrator"_a,
        "The integrator's stability bound on the damping number dt * lambda_max (docs/model.md#time-integration).");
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
      .def_rw("hertz", &ContactParams::hertz)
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
  m.def("adapted_skin", &adaptedSkin, "skin"_a, "bridge_range"_a, "lasted"_a, "dense"_a,
        "The next Verlet list's skin [d] with neighbor_skin = 'auto' (RebuildCriterion.h).");
  m.def("threads", &engineThreads, "OpenMP threads a realization's step uses.");
  m.def("set_threads", &setEngineThreads, "n"_a, "Set the OpenMP threads of a step (bits unchanged).");
  m.def("normal_damping", &normalDampingFor, "kn"_a, "mbar"_a, "e_n"_a,
        "gamma_n [1 / tau_c] giving a linear contact the restitution e_n (NormalSpringDashpot.h).");
  m.def("contact_duration", &linearContactDuration, "kn"_a, "gamma_n"_a, "mbar"_a,
        "Duration [tau_c] of a linear contact; inf when overdamped (NormalSpringDashpot.h).");
  m.def("bridge_range",
        [](const BridgeParams& b, double rMin) { return bridgeRange(withDerived(b), rMin, kWallRadius); },
        "bridge"_a, "r_min"_a,
        "Largest rupture distance [d] of any pair, disks of radius >= r_min [d] and wall disks.");
  m.def("bridge_force", [](const BridgeParams& b, double R, double s) { return bridgeForce(b, R, s); });
  m.def("bridge_radius", [](const BridgeParams& b, double ri, double rj) { return bridgeRadius(b, ri, rj); });
  m.def("bridge_energy",
        [](const BridgeParams& b, double R, double s) { return bridgeEnergy(withDerived(b), R, s); });
  m.def("rupture_distance",
        [](const BridgeParams& b, double R) { return ruptureDistance(withDerived(b), R); });

  nb::class_<WallParams>(m, "WallParams")
      .def(nb::init<>())
      .def_rw("enabled", &WallParams::enabled)
      .def_rw("motion", &WallParams::motion)
      .def_rw("L0", &WallParams::L0)
      .def_rw("vc", &WallParams::vc)
      .def_rw("cx", &WallParams::cx)
      .def_rw("cy", &WallParams::cy)
      .def_rw("mass", &WallParams::mass);

  nb::class_<FireParams>(m, "FireParams")
      .def(nb::init<>())
      .def_rw("alpha_start", &FireParams::alphaStart)
      .def_rw("f_alpha", &FireParams::fAlpha)
      .def_rw("n_min", &FireParams::nMin)
      .def_rw("force_tolerance", &FireParams::forceTolerance,
              "converged when every disk's |F_i| is below this [m d / tau_c^2]")
      .def_rw("max_steps", &FireParams::maxSteps);
  nb::class_<FireResult>(m, "FireResult")
      .def_ro("steps", &FireResult::steps)
      .def_ro("restarts", &FireResult::restarts)
      .def_ro("max_force", &FireResult::maxForce, "[m d / tau_c^2]")
      .def_ro("converged", &FireResult::converged)
      .def_ro("failure", &FireResult::failure)
      .def_ro("energy_rises_after_restart", &FireResult::energyRisesAfterRestart);
  nb::class_<SystemParams>(m, "SystemParams")
      .def(nb::init<>())
      .def_rw("contact", &SystemParams::contact)
      .def_rw("bridge", &SystemParams::bridge)
      .def_rw("bridge_range", &SystemParams::bridgeRange)
      .def_rw("dt", &SystemParams::dt)
      .def_rw("integrator", &SystemParams::integrator)
      .def_rw("gear_c0", &SystemParams::gearC0)
      .def_rw("drag", &SystemParams::drag)
      .def_rw("skin", &SystemParams::skin)
      .def_rw("adaptive_skin", &SystemParams::adaptiveSkin)
      .def_rw("max_overlap", &SystemParams::maxOverlap)
      .def_rw("reorder_every", &SystemParams::reorderEvery,
              "steps between re-orderings of the disks into strips (0: never)")
      .def_rw("walls", &SystemParams::walls);

  nb::class_<SystemState> state(m, "State",
                                "Everything needed to continue a run bit-identically, as named "
                                "arrays (checkpoints save and restore them by name).");
  state.def(nb::init<>()).def_rw("step", &SystemState::step);
  arrayProperty(state, "x", &SystemState::x, "centres x [d], shape (N,)");
  arrayProperty(state, "y", &SystemState::y, "centres y [d], shape (N,)");
  arrayProperty(state, "theta", &SystemState::th, "angles [rad], shape (N,)");
  arrayProperty(state, "vx", &SystemState::vx, "[d / tau_c], shape (N,)");
  arrayProperty(state, "vy", &SystemState::vy, "[d / tau_c], shape (N,)");
  arrayProperty(state, "omega", &SystemState::w, "angular velocities [1 / tau_c], shape (N,)");
  arrayProperty(state, "gear", &SystemState::gear, "Gear's own arrays (opaque; empty for Verlet)");
  arrayProperty(state, "force", &SystemState::force, "Verlet's stored forces (opaque; empty for Gear)");
  arrayProperty(state, "hist_i", &SystemState::histI, "history entries: disk i, shape (H,)");
  arrayProperty(state, "hist_j", &SystemState::histJ, "disk j, or the wall-disk index, shape (H,)");
  arrayProperty(state, "hist_wall", &SystemState::histWall, "1 for a wall pair, shape (H,)");
  arrayProperty(state, "hist_xi", &SystemState::histXi, "springs [d], shape (2 H,)");
  arrayProperty(state, "hist_flags", &SystemState::histFlags, "touching / bridge flags, shape (H,)");
  arrayProperty(state, "order", &SystemState::order,
                "the engine's order: the disk kept at each place, shape (N,); empty: none");
  arrayProperty(state, "wall_x0", &SystemState::wallX0, "wall disks at the segment start [d]");
  arrayProperty(state, "wall_y0", &SystemState::wallY0, "wall disks at the segment start [d]");
  state.def_prop_rw(
      "wall_segment",
      [](const SystemState& st) { return toNumpy(std::vector<double>{st.wallL0, st.wallT0, st.wallVc}); },
      [](SystemState& st, Array1 a) {
        if (a.shape(0) != 3) throw nb::value_error("wall_segment: (L0, t0, v_c) expected");
        st.wallL0 = a.data()[0];
        st.wallT0 = a.data()[1];
        st.wallVc = a.data()[2];
      },
      nb::for_getter(nb::rv_policy::automatic),
      nb::for_setter("(L0 [d], t0 [tau_c], v_c [d / tau_c]) of the walls' current segment"));
  g_stateArrays.push_back("wall_segment");
  state.attr("ARRAYS") = nb::cast(g_stateArrays);

  nb::class_<System> system(m, "System");
  system.def(
      "__init__",
      [](System* self, const SystemParams& p, Array1 x, Array1 y, Array1 d, Array1 mass,
         Array1 vx, Array1 vy, Array1 w) {
        new (self) System(p, fromArray<double>(x), fromArray<double>(y), fromArray<double>(d),
                          fromArray<double>(mass), fromArray<double>(vx), fromArray<double>(vy),
                          fromArray<double>(w));
      },
      "params"_a, "x"_a, "y"_a, "d"_a, "m"_a, "vx"_a, "vy"_a, "w"_a);
  bindDriver(system);
  // the CPU driver's own members beyond the contract (tests, the benchmark's notes)
  system.def_prop_ro("rebuild_count", &System::rebuildCount)
      .def("order", [](const System& s) { return toNumpy(std::vector<int>(s.order())); },
           "the engine's order: the index of the disk kept at each place, shape (N,)")
      .def("torque", [](const System& s) { return toNumpy(s.userOrder(s.disks().tq)); })
      .def("wall_mask", [](const System& s) { return toNumpy(s.walls().mask()); })
      .def("wall_kinematics",
           [](const System& s, double t) {
             std::vector<double> x, y, vx, vy;
             s.walls().kinematicsAt(t, x, y, vx, vy);
             return nb::make_tuple(toNumpy(x), toNumpy(y), toNumpy(vx), toNumpy(vy));
           })
      .def("contact_network_spans", &System::contactNetworkSpans)
      .def("rebuild_neighbors", &System::rebuildNeighbors)
      .def("neighbor_pairs", [](const System& s) {
        std::vector<int> pi, pj, wi, wj;
        s.neighborPairs(pi, pj, wi, wj);
        return nb::make_tuple(toNumpy(pi), toNumpy(pj), toNumpy(wi), toNumpy(wj));
      });

  // Hooks the tests use to reach into the CPU driver; not part of the driver contract
  // (src/forcechain/driver.py), so a GPU driver need not provide them.
  nb::module_ debug = m.def_submodule(
      "debug", "Test hooks into the CPU driver's internals (not part of the driver contract).");
  debug.def(
      "set_pair_path",
      [](System& s, const std::string& path) {
        using P = System::PairPath;
        if (path == "auto") return s.setPairPath(P::Auto);
        if (path == "scalar") return s.setPairPath(P::Scalar);
        if (path == "simd_full") return s.setPairPath(P::SimdFull);
        if (path == "simd_stuck_first") return s.setPairPath(P::SimdStuckFirst);
        throw nb::value_error("path: auto, scalar, simd_full or simd_stuck_first");
      },
      "system"_a, "path"_a,
      "Force one path of the pair loop (auto, scalar: one pair at a time, simd_full, "
      "simd_stuck_first); every path gives the same bits.");
  debug.def(
      "result_ring", [](const System& s) { return s.resultRing(); }, "system"_a,
      "Buffers of the one-thread pass's result ring (0: the global layout).");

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
