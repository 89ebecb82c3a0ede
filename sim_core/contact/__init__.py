"""Wheel–rail contact: profiles, rigid contact geometry and tables, conicity, Hertz and creep laws."""
