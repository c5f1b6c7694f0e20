"""The ranges the solver accepts, in one place; the API's request bounds are built from them.

A request outside these is refused with an ``invalid_input``
:class:`~solver.domain.LaunchError` naming the field; the web layer's
pydantic models use the same numbers, so a request the API accepts is one
the solver accepts.
"""

#: Steepest rail elevation [deg].
MAX_ELEVATION_DEG = 45
#: Largest friction coefficient of the cradle on the rail [-].
MAX_FRICTION_COEFFICIENT = 2
#: Densest air [kg/m³] (sea-level air is 1.225).
MAX_AIR_DENSITY_KG_M3 = 2
#: Most cords of one set [-].
MAX_CORD_COUNT = 64
#: Most runner-up designs a sizing (nominal or robust) returns [-].
MAX_ALTERNATIVES = 20
#: Cord temperatures the force's temperature scaling is used over [°C].
TEMPERATURE_RANGE_C = (-60.0, 60.0)
#: Largest ageing factor on the cord force (0 excluded) [-].
MAX_DERATING = 1.5
#: Largest speed margin over stall [-].
MAX_SPEED_MARGIN = 2.0
#: Largest acceleration limit a request may set [g].
MAX_ACCELERATION_LIMIT_G = 100.0
#: Most scenarios of one robust request (masses × temperatures × thrust cases) [-].
MAX_SCENARIOS = 32
#: Most cells of the interior check chart of a robust design [-].
MAX_CHECK_CELLS = 400
#: Most cells of one setting chart [-].
MAX_CHART_CELLS = 2000
