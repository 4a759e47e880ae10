-- Kernel counters of a run: the collapse's list rebuilds, its wall time by
-- kernel stage (JSON object, s) and what the sleep switch did (JSON object, or null when
-- the job did not enable it).

ALTER TABLE results ADD COLUMN rebuilds_collapse INTEGER;
ALTER TABLE results ADD COLUMN stage_s_collapse TEXT;
ALTER TABLE results ADD COLUMN sleep TEXT;
