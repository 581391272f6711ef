"""The built-in catalogue: cases (*.toml) and sweeps (sweeps/*.toml), installed as the package data sphbench._catalogue."""
