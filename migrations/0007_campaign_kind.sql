-- Whose jobs a campaign holds: a campaign file's ('campaign') or a calibration's runs
-- ('calibration', the campaign named after the calibration). The two may not share a name:
-- each would retire the other's jobs. A name that both used before this column existed is
-- 'clash' (the calibration's row is there, but a campaign file registered last): the store
-- refuses to register either under it again; what it stored stays readable.

ALTER TABLE campaigns ADD COLUMN kind TEXT NOT NULL DEFAULT 'campaign'
    CHECK (kind IN ('campaign', 'calibration', 'clash'));

UPDATE campaigns SET kind = 'calibration'
WHERE name IN (SELECT name FROM calibrations);

-- A calibration registers its own file (with its "targets"); a campaign file has none.
UPDATE campaigns SET kind = 'clash'
WHERE kind = 'calibration'
  AND (CASE WHEN json_valid(content) THEN json_type(content, '$.targets') END) IS NULL;
