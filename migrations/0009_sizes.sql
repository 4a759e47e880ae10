-- Each run's size classes: largest over smallest volume-equivalent diameter, and the table
-- of classes with what its sample realised (null for one size, and for results stored
-- before runs recorded them).
ALTER TABLE results ADD COLUMN size_ratio REAL;
ALTER TABLE results ADD COLUMN sizes TEXT;
