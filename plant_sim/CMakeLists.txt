# plant_sim: the high-fidelity EMA pair model (issue 3).
