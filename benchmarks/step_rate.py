"""ns per particle-step of the reference system beside LAMMPS; see forcechain/bench.py.

python benchmarks/step_rate.py --steps 20000 --reps 3 [--sizes 500,2000,8000,18000]
"""

from forcechain.bench import main

if __name__ == "__main__":
    main()
