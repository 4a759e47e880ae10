-- Calibrations: a calibration file's rounds are the jobs of the campaign of the same
-- name; this table keeps the file and the calibration's record (JSON: the rounds with
-- their points, seeds and job keys, the posterior after each round, the surrogates'
-- curves, the outcome and the validation runs), written after every round.

CREATE TABLE calibrations (
    name        TEXT PRIMARY KEY REFERENCES campaigns(name),
    file_path   TEXT NOT NULL,
    content     TEXT NOT NULL,
    state       TEXT NOT NULL CHECK (state IN ('running', 'done')),
    record      TEXT NOT NULL,
    updated_at  REAL NOT NULL
);
