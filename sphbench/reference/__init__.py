"""Reference solutions the reports compare with: closed forms (analytic) and the plate FEM (fem_plate)."""
