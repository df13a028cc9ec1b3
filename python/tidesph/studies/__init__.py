"""The studies behind run/reproduce and run/bench, each a module with a main() (python3 -m
tidesph.studies.NAME --help): reproduce, tde, accuracy, stress, faults, behaviour, scaling,
convergence, divergence."""
