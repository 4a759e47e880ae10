-- Slurm job arrays: each submission of a campaign's jobs, and the array and task each
-- job was last handed to. A job out at Slurm stays 'pending' until its result file is
-- collected; whether it is queued or running is asked of `squeue`.

CREATE TABLE slurm_arrays (
    -- Slurm's array job id (as `sbatch --parsable` prints it, without a cluster name).
    array_id     TEXT PRIMARY KEY,
    campaign     TEXT NOT NULL REFERENCES campaigns(name),
    script       TEXT NOT NULL,
    manifest     TEXT NOT NULL,
    tasks        INTEGER NOT NULL,
    jobs         INTEGER NOT NULL,
    submitted_at REAL NOT NULL
);

ALTER TABLE jobs ADD COLUMN slurm_array_id TEXT;
ALTER TABLE jobs ADD COLUMN slurm_task INTEGER;
