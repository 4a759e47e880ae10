-- Grains along one side of the base, N_side, as the run computed it (null for a result
-- stored before runs computed it, and where the run has none).
ALTER TABLE results ADD COLUMN n_side REAL;
