-- Each run's grain: its name, the hash of its geometry, its members and volume, and its
-- shape indices (null for a result stored before runs recorded them).
ALTER TABLE results ADD COLUMN grain_name TEXT;
ALTER TABLE results ADD COLUMN grain_hash TEXT;
ALTER TABLE results ADD COLUMN grain_members INTEGER;
ALTER TABLE results ADD COLUMN grain_volume REAL;
ALTER TABLE results ADD COLUMN grain_convexity REAL;
ALTER TABLE results ADD COLUMN grain_sphericity REAL;
ALTER TABLE results ADD COLUMN grain_elongation REAL;
ALTER TABLE results ADD COLUMN grain_flatness REAL;
ALTER TABLE results ADD COLUMN grain_aspect_ratio REAL;
