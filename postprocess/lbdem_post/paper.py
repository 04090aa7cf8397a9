"""The paper's numbers and statements that the report sets lbdem's beside (section 5 of
Coupled DEM-LBM Simulation of Saturated Flow Velocity Characteristics in Column Leaching)."""

# The paper's numbers (section 5; speeds in cm/s). Each row: irrigation rate Q [mL/s],
# porosity n, peak (mode) of the speed distribution, maximum speed.
PAPER_FIG10 = [  # section 5.3, Fig. 10 (n = 35 %)
    {"rate": 0.3, "porosity": 0.35, "peak_cm": 0.142, "max_cm": 1.68},
    {"rate": 0.4, "porosity": 0.35, "peak_cm": 0.284, "max_cm": 1.73},
    {"rate": 0.5, "porosity": 0.35, "peak_cm": 0.336, "max_cm": 1.99},
]
PAPER_FIG12 = [  # section 5.4: peaks of Fig. 12, maxima at the pore throat of Fig. 11 (Q = 0.5 mL/s)
    {"rate": 0.5, "porosity": 0.25, "peak_cm": 0.147, "max_cm": 1.70},
    {"rate": 0.5, "porosity": 0.30, "peak_cm": 0.289, "max_cm": 1.85},
    {"rate": 0.5, "porosity": 0.35, "peak_cm": 0.341, "max_cm": 2.00},
]
PAPER_QUOTES = [
    ("section 5.2, Fig. 8 (n = 35 %, Q = 0.5 mL/s)",
     "\"the fluid velocity increases when the fluid is close to the pore throat and the maximum fluid "
     "velocity (v_max = 2 cm/s) is obtained at the centre of the pore throat\""),
    ("section 5.3, Fig. 10 (n = 35 %)",
     "at 0.3, 0.4 and 0.5 mL/s \"the corresponding velocity curves reach the maximum values of 0.142 cm/s, "
     "0.284 cm/s and 0.336 cm/s respectively, and the maximum values are 1.68 cm/s, 1.73 cm/s and "
     "1.99 cm/s\" (the first three are the peaks of the distributions)"),
    ("section 5.4, Fig. 11 (Q = 0.5 mL/s)",
     "at porosities of 25 %, 30 % and 35 % \"the corresponding maximum fluid velocities at the pore throat "
     "are 1.70 cm/s, 1.85 cm/s, and 2.00 cm/s\""),
    ("section 5.4, Fig. 12 (Q = 0.5 mL/s)",
     "at 25 %, 30 % and 35 % \"the corresponding peaks of the curves are obtained at 0.147 cm/s, 0.289 cm/s "
     "and 0.341 cm/s\""),
    ("section 4",
     "at 0.5 mL/s \"the maximum flow rates range from 1.70 cm/s to 2.0 cm/s\"; section 4 names the "
     "porosities 20, 25 and 30 %, section 5.4 and Figs. 11-12 use 25, 30 and 35 %"),
    ("section 5.2, Figs. 6c and 8",
     "the main seepage channel of the simulation \"is in good agreement with the experimental result\" "
     "(the red line of Fig. 6c); compared by eye, no distance given"),
    ("section 5.2 and conclusions",
     "the field \"is mainly composed of the fluid stagnant zone, the fluid transition zone and the fluid "
     "flow zone\"; no thresholds or areas given; \"the fluid domain is still dominated by low-velocity flow\""),
]

CM = 100.0


def paper_cases(rate, porosity):
    """The paper's rows for a run of irrigation rate `rate` [mL/s] and porosity `porosity`:
    [(source, row)]; a run without a known porosity matches Fig. 10's row of its rate (n = 35 %)."""
    out = []
    if rate is None:
        return out
    for source, table in (("section 5.3, Fig. 10", PAPER_FIG10), ("section 5.4, Figs. 11-12", PAPER_FIG12)):
        for row in table:
            if abs(row["rate"] - rate) > 1e-6:
                continue
            if porosity is None and not (source.endswith("10")):
                continue
            if porosity is not None and abs(row["porosity"] - porosity) > 5e-3:
                continue
            out.append((source, row))
    return out


# The paper's column (sections 3-5, cases/column.toml): a 60 mm wide, 180 mm high section (2D), or
# a 60 mm cylinder of 180 mm of fluid along z (3D, cases/column3d.toml), packed with beads and
# irrigated at Q through its top (2D: the top side; 3D: the front face, z = depth), Q mapped onto
# the section through the 60 mm column's area.
COLUMN_WIDTH_M = 0.06
COLUMN_HEIGHT_M = 0.18
COLUMN_INLET = {2: "top", 3: "front"}


def paper_column(run, cylinder=None):
    """(True, what) when the run is the paper's column, else (False, why not): its numbers compare
    with the paper's only then. From what lbdem wrote: the domain (summary.json's lattice x the
    fields' dx; in 3D the column's wall, `cylinder` = (x, y, radius) of geometry.cylinder_of) within
    half a lattice spacing of the column's 60 mm x 180 mm, particles, and summary.json's irrigation
    through the column's top with the 60 mm column's diameter. The rate and porosity then pick the
    paper's rows (paper_cases)."""
    f, s = run.fields, run.summary
    tol = 0.5 * f.dx * (1 + 1e-9) + 1e-12

    def mm(v):
        return f"{1e3 * v:.4g} mm"

    if f.dim == 3:
        if cylinder is None:
            return False, "a box without the column's cylindrical wall (domain.cylinder_diameter)"
        width, what = 2.0 * cylinder[2], "the cylinder's diameter"
    else:
        width, what = f.nx * f.dx, "the section's width"
    height = f.vertical_nodes * f.dx
    if abs(width - COLUMN_WIDTH_M) > tol:
        return False, f"{what} is {mm(width)}, the paper's column {mm(COLUMN_WIDTH_M)}"
    if abs(height - COLUMN_HEIGHT_M) > tol:
        return False, f"the fluid is {mm(height)} high, the paper's column {mm(COLUMN_HEIGHT_M)}"
    if not run.particles:
        return False, "no particles: no packed bed"
    irr = s.get("irrigation") or {}
    if irr.get("rate_ml_per_s") is None:
        return False, "not irrigated at a rate Q (no [irrigation] in summary.json)"
    inlet = COLUMN_INLET[f.dim]
    if irr.get("inlet_side") != inlet:
        return False, (f"irrigated through the {irr.get('inlet_side')} side, the paper's column through its top "
                       f"({inlet})")
    d = irr.get("column_diameter_m")
    if not isinstance(d, (int, float)) or abs(d - COLUMN_WIDTH_M) > 1e-6:
        return False, f"Q mapped through a column diameter of {d} m, the paper's column's is {COLUMN_WIDTH_M} m"
    return True, (f"the paper's column: {mm(width)} x {mm(height)} ({what} x the height), "
                  f"{len(run.particles)} particles, irrigated at Q = {irr['rate_ml_per_s']:g} mL/s through its top")
