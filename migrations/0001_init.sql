-- Campaigns, their jobs (states and leases) and one result row per finished job.
-- Times are unix seconds (REAL).

CREATE TABLE campaigns (
    name        TEXT PRIMARY KEY,
    description TEXT NOT NULL,
    file_path   TEXT NOT NULL,
    file_hash   TEXT NOT NULL,
    content     TEXT NOT NULL,
    -- JSON list of the parameter paths that vary (the report's default grouping).
    varying     TEXT NOT NULL,
    created_at  REAL NOT NULL,
    updated_at  REAL NOT NULL
);

CREATE TABLE jobs (
    id           INTEGER PRIMARY KEY,
    campaign     TEXT NOT NULL REFERENCES campaigns(name),
    key          TEXT NOT NULL,
    -- 1 while the job is in the campaign file's latest expansion.
    current      INTEGER NOT NULL DEFAULT 1,
    position     INTEGER NOT NULL,
    replicate    INTEGER NOT NULL,
    seed         INTEGER NOT NULL,
    sample_key   TEXT NOT NULL,
    -- JSON object: the varied parameters' values by path.
    params       TEXT NOT NULL,
    job          TEXT NOT NULL,
    state        TEXT NOT NULL DEFAULT 'pending'
                 CHECK (state IN ('pending', 'running', 'done', 'failed')),
    attempts     INTEGER NOT NULL DEFAULT 0,
    lease_owner  TEXT,
    lease_expires_at REAL,
    created_at   REAL NOT NULL,
    started_at   REAL,
    finished_at  REAL,
    error        TEXT,
    UNIQUE (campaign, key)
);

CREATE INDEX jobs_claim ON jobs (state, campaign, position);

CREATE TABLE results (
    job_id                INTEGER PRIMARY KEY REFERENCES jobs(id),
    status                TEXT NOT NULL,
    device                TEXT NOT NULL,
    n_part                INTEGER NOT NULL,
    seed                  INTEGER NOT NULL,
    dt                    REAL NOT NULL,
    dt_fraction           REAL NOT NULL,
    t_ref_s               REAL NOT NULL,
    rho                   REAL NOT NULL,
    wall_speed_m_s        REAL,
    steps_generation      INTEGER NOT NULL,
    steps_collapse        INTEGER NOT NULL,
    sim_time_generation_s REAL NOT NULL,
    sim_time_s            REAL NOT NULL,
    wall_s_generation     REAL NOT NULL,
    wall_s_collapse       REAL NOT NULL,
    wall_s_measure        REAL NOT NULL,
    wall_s_total          REAL GENERATED ALWAYS AS
                          (wall_s_generation + wall_s_collapse + wall_s_measure) VIRTUAL,
    steps_per_s           REAL NOT NULL,
    cundall_number        REAL NOT NULL,
    initial_particles     INTEGER NOT NULL,
    lost_particles        INTEGER NOT NULL,
    remaining_particles   INTEGER NOT NULL,
    heap_formed           INTEGER NOT NULL,
    sample_from_cache     INTEGER NOT NULL,
    sample_file           TEXT,
    aor_deg               REAL,
    aor_std_deg           REAL,
    aor_jgs_deg           REAL,
    surface_points        INTEGER,
    void_ratio_initial    REAL,
    void_ratio_initial_reference REAL,
    void_ratio_initial_tet REAL,
    void_ratio_final      REAL,
    void_ratio_final_tet  REAL,
    coordination_initial  REAL,
    coordination_initial_pairs REAL,
    coordination_initial_no_rattlers REAL,
    coordination_final    REAL,
    coordination_final_pairs REAL,
    coordination_final_no_rattlers REAL,
    rattlers_final        INTEGER,
    mean_stress_pa        REAL,
    phi_mob_deg           REAL,
    -- The structured fields, as JSON text.
    aor_linear            TEXT NOT NULL,
    aor_quad              TEXT NOT NULL,
    aor_window            TEXT NOT NULL,
    aor_scan              TEXT NOT NULL,
    stress_tensor_pa      TEXT NOT NULL,
    principal_stresses_pa TEXT NOT NULL,
    wall_time_s           TEXT NOT NULL,
    diagnostics           TEXT NOT NULL,
    notes                 TEXT NOT NULL,
    warnings              TEXT NOT NULL,
    errors                TEXT NOT NULL,
    -- The whole result as `simulate --json` prints it.
    result_json           TEXT NOT NULL,
    recorded_at           REAL NOT NULL
);
