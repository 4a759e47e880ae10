-- Checkpoints and controls: a job stopped on purpose with a checkpoint (a second Ctrl-C
-- of the local pool, Slurm's warning before a time limit) is 'interrupted' and goes on
-- from its checkpoint when it is claimed or submitted again; a pending job cancelled from
-- the status page is 'cancelled' (never claimed until `resume --retry-cancelled`); a running job's progress record
-- (JSON: phase, steps, simulated time, last checkpoint) is kept with its heartbeat; a
-- result says from which steps it was resumed and which checkpoints were set aside.
-- SQLite cannot change a CHECK constraint: the jobs table is rebuilt (the store runs its
-- migrations with foreign keys off and checks them after).

CREATE TABLE jobs_new (
    id           INTEGER PRIMARY KEY,
    campaign     TEXT NOT NULL REFERENCES campaigns(name),
    key          TEXT NOT NULL,
    current      INTEGER NOT NULL DEFAULT 1,
    position     INTEGER NOT NULL,
    replicate    INTEGER NOT NULL,
    seed         INTEGER NOT NULL,
    sample_key   TEXT NOT NULL,
    params       TEXT NOT NULL,
    job          TEXT NOT NULL,
    state        TEXT NOT NULL DEFAULT 'pending'
                 CHECK (state IN ('pending', 'running', 'interrupted', 'done', 'failed', 'cancelled')),
    attempts     INTEGER NOT NULL DEFAULT 0,
    lease_owner  TEXT,
    lease_expires_at REAL,
    created_at   REAL NOT NULL,
    started_at   REAL,
    finished_at  REAL,
    error        TEXT,
    slurm_array_id TEXT,
    slurm_task   INTEGER,
    progress     TEXT,
    UNIQUE (campaign, key)
);

INSERT INTO jobs_new (id, campaign, key, current, position, replicate, seed, sample_key,
                      params, job, state, attempts, lease_owner, lease_expires_at,
                      created_at, started_at, finished_at, error, slurm_array_id, slurm_task)
SELECT id, campaign, key, current, position, replicate, seed, sample_key,
       params, job, state, attempts, lease_owner, lease_expires_at,
       created_at, started_at, finished_at, error, slurm_array_id, slurm_task
FROM jobs;

DROP TABLE jobs;
ALTER TABLE jobs_new RENAME TO jobs;
CREATE INDEX jobs_claim ON jobs (state, campaign, position);

ALTER TABLE results ADD COLUMN resumed_from_steps TEXT;
ALTER TABLE results ADD COLUMN checkpoints_set_aside TEXT;
-- The heap's outer-surface points (x~, y~) that the angle's fits take (JSON list).
ALTER TABLE results ADD COLUMN aor_profile TEXT;
