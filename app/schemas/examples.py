"""The paper's numerical example (Novaković & Medar 2013) as OpenAPI examples.

70 kg (UAV 65 + cradle 5), stroke 5 m, cord path 14.5 m, 250 N constant
thrust, μ = 0.1, 4 cords of 8 m. The paper's speeds come from 0.175 rad,
i.e. 10.0268°; it says 15° (physics brief, errata).
"""

PAPER_UAV = {"mass_kg": 65, "stall_speed_m_s": 18.7, "thrust": {"kind": "constant", "thrust_n": 250}}
PAPER_CRADLE = {"mass_kg": 5, "friction_coefficient": 0.1}
PAPER_RAIL = {"stroke_m": 5, "elevation_deg": 15, "cord_path_length_m": 14.5, "roller_travel_m": 1.0}
PAPER_REAL_CORD = {"kind": "linear", "force_at_zero_n": 330, "force_per_unit_strain_n": 979.2}

SIMULATION_EXAMPLE = {
    "uav": PAPER_UAV,
    "cradle": PAPER_CRADLE,
    "rail": {**PAPER_RAIL, "elevation_deg": 10.0268, "roller_travel_m": 0},
    "environment": {"air_density_kg_m3": 1.225},
    "configuration": {"cord": PAPER_REAL_CORD, "count": 4, "cord_length_m": 8, "roller_displacement_m": 0},
}

DESIGN_EXAMPLE = {
    "name": "paper rail, Ø18 sandow",
    "uav": PAPER_UAV,
    "cradle": PAPER_CRADLE,
    "rail": PAPER_RAIL,
    "requirements": {"speed_margin": 0.15, "max_acceleration_g": 10, "min_elongation": 0.2, "max_elongation": 0.8},
    "search": {"cord_ids": ["sandow-18"], "max_cords": 16, "objective": "min_peak_acceleration", "alternatives": 3},
}

CORD_EXAMPLE = {
    "id": "acme-16", "name": "Acme 16 mm shock cord", "diameter_mm": 16,
    "elongation": [0.2, 0.5, 0.8], "force_n": [420, 650, 880],
    "mass_kg_per_m": 0.23, "min_elongation": 0.2, "max_elongation": 0.8, "rated_load_n": 1500,
}

#: Four dummy-mass shots on the paper's rail with 5 × sandow-18 cut to 9 m. Synthetic: the exit speeds of
#: the tests' independent integration at μ = 0.16, k = 0.85, plus seeded 0.02 m/s noise
#: (tests/app/api/routes/test_calibrations.py), rounded to the millimetre per second.
CALIBRATION_EXAMPLE = {
    "name": "dummy shots, paper rail",
    "launcher": {"rail": PAPER_RAIL, "cord": {"id": "sandow-18"}, "count": 5, "cord_length_m": 9.0},
    "cradle": PAPER_CRADLE,
    "shots": [{"uav_mass_kg": 50, "roller_displacement_m": 0.65, "exit_speed_m_s": 23.093},
              {"uav_mass_kg": 70, "roller_displacement_m": 0.65, "exit_speed_m_s": 19.733},
              {"uav_mass_kg": 90, "roller_displacement_m": 0.80, "exit_speed_m_s": 17.757},
              {"uav_mass_kg": 70, "roller_displacement_m": 0.72, "exit_speed_m_s": 19.962}],
    "estimate": ["friction_coefficient", "force_factor"],
    "noise": {"exit_speed_m_s": 0.02},
}
