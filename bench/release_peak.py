"""Before/after release-peak figures on the three cord-heavy designs of tests/solver/test_lumped_cord_mass.py.

Run: .venv/bin/python bench/release_peak.py  ("before" = the lumped m_eff model alone, as reported until now)."""
import sys; sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "tests" / "solver"))
from test_lumped_cord_mass import DESIGNS, chain_launch
from solver.simulate import simulate
for d in DESIGNS:
    r = simulate(d.launch(), compare_without_cord_mass=False)
    c = chain_launch(d)
    m = d.uav_mass_kg + d.cradle_mass_kg
    before = max(r.release_acceleration_g * m / r.effective_mass_kg, float(max(r.trajectory.acceleration_g[1:])))
    print(f"{d.name}: cords {r.cords_mass_kg:.1f} kg on {m:.0f} kg; peak before {before:.3f} g, after {r.peak_acceleration_g:.3f} g, "
          f"chain {c.peak_acceleration_g:.3f} g ({(before/c.peak_acceleration_g-1)*100:+.2f} % -> {(r.peak_acceleration_g/c.peak_acceleration_g-1)*100:+.2f} %); "
          f"exit {r.exit_speed_m_s:.3f} vs chain {c.exit_speed_m_s:.3f} m/s ({(r.exit_speed_m_s/c.exit_speed_m_s-1)*100:+.2f} %)")
