#pragma once
namespace forcechain {
/// All physics is in double precision: bit-reproducibility and the step-for-step
/// comparison with LAMMPS (docs/model.md#contact-law) are defined in doubles.
using Real = double;
}  // namespace forcechain
