-- A Hertz–Mindlin run's Rayleigh time of its smallest contact radius, s (null for the
-- linear law, and for results stored before runs recorded it).
ALTER TABLE results ADD COLUMN t_rayleigh_s REAL;
