-- 005_stage_failed.sql -- a stage whose reduction fails is recorded as
-- 'failed'.
--
-- A stage can run to the end of its measurement window and still give no
-- result: the reduction refuses a window whose mean dp is not positive (a
-- transducer zero offset larger than the signal), or that holds no usable
-- frame.  The sequencer then records the stage as 'failed' and the reason as
-- an event; 001's CHECK did not allow that value, so the stage write failed
-- and took the whole test down with "CHECK constraint failed".
--
-- SQLite cannot change a CHECK in place, so the table is rebuilt: a new
-- table with the wider CHECK, the rows copied, the old one dropped and the
-- new one renamed.  store.c runs this file and the user_version bump in one
-- transaction, so an interrupted migration leaves the old table whole.  No
-- other table, view or trigger refers to stage, and foreign_keys stays on:
-- the copied rows satisfy stage's own REFERENCES test(id) as they did.

CREATE TABLE stage_new (
	test_id          INTEGER NOT NULL REFERENCES test(id),
	idx              INTEGER NOT NULL CHECK (idx >= 0),
	stress_target_Pa REAL,
	flow_target_m3s  REAL,
	fines_target     REAL,                     -- kg/kg
	t_start_s        REAL,
	t_at_stress_s    REAL,
	t_stable_s       REAL,
	t_end_s          REAL,
	status           TEXT NOT NULL CHECK (status IN
	                   ('running', 'measured', 'unstable', 'failed', 'aborted')),
	PRIMARY KEY (test_id, idx)
) STRICT;

INSERT INTO stage_new (test_id, idx, stress_target_Pa, flow_target_m3s, fines_target,
                       t_start_s, t_at_stress_s, t_stable_s, t_end_s, status)
	SELECT test_id, idx, stress_target_Pa, flow_target_m3s, fines_target,
	       t_start_s, t_at_stress_s, t_stable_s, t_end_s, status
	FROM stage;

DROP TABLE stage;
ALTER TABLE stage_new RENAME TO stage;
