"""Request and response bodies of the HTTP API (pydantic v2).

Units are SI and part of every field name; angles are in degrees;
accelerations in g with g = 9.81 m/s² (the solver's ``solver.domain.G``).
"""
