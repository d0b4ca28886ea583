-- 004_wide_frame.sql -- one row per frame with one column per channel,
-- instead of one row per sample: 20 bytes a sample become about 9.
--
-- Why: a `sample` row repeated test_id and tick and carried the channel
-- number and a record header for every single value, so the key took more
-- room than the value.  A wide row stores the key once per frame and each
-- value in its record as SQLite's REAL (8 bytes, fewer when it holds an
-- integer, none for NULL).  Values are copied, never converted: a REAL
-- column gives back the same double that was stored.
--
-- The query interface does not change: raw_samples(test_id, stage_index,
-- t_s, channel, value) is a view again, now unpivoting the frame row with
-- the channel table; a view `sample(test_id, tick, chan, value)` keeps the
-- old table's shape for the scripts that read it.  Both are plain SQL, so
-- the stock sqlite3 shell and Python's sqlite3 read them.  CROSS JOIN makes
-- SQLite loop over frames outside and channels inside, and NOT INDEXED
-- makes it read the channels in id order rather than through the index on
-- their names, so rows come in the old order (test, tick, channel) without
-- an ORDER BY that would cost every query a sort.
--
-- The channel columns are named after the channels and are in enum chan
-- order; store.c checks that at open.  A channel appended to the
-- dictionary later is an `ALTER TABLE frame ADD COLUMN` in a new migration
-- that also recreates the two views; older frames then read NULL for it,
-- the same as a dropout.
--
-- Existing databases: the frames and their samples are pivoted into the new
-- table in this migration's transaction; store.c then VACUUMs once so that
-- the freed pages are returned to the file system.

CREATE TABLE frame_wide (
	test_id   INTEGER NOT NULL REFERENCES test(id),
	tick      INTEGER NOT NULL,
	t_s       REAL NOT NULL,
	stage_idx INTEGER,
	state     INTEGER,
	stress_sp REAL,
	stress    REAL,
	ramp_sp   REAL,
	flow_sp   REAL,
	flow      REAL,
	pump_vol  REAL,
	bpr_sp    REAL,
	p_in      REAL,
	p_out     REAL,
	dp        REAL,
	temp_sp   REAL,
	temp      REAL,
	width_l   REAL,
	width_r   REAL,
	stir_sp   REAL,
	stir      REAL,
	fines_sp  REAL,
	route_sp  REAL,
	status    REAL,
	PRIMARY KEY (test_id, tick)
) STRICT, WITHOUT ROWID;

-- Each value by a primary-key seek into sample; a channel without a sample
-- row reads NULL, exactly as before (no reading).
INSERT INTO frame_wide
SELECT f.test_id, f.tick, f.t_s, f.stage_idx, f.state,
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 0),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 1),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 2),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 3),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 4),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 5),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 6),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 7),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 8),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 9),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 10),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 11),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 12),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 13),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 14),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 15),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 16),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 17),
	(SELECT value FROM sample WHERE test_id = f.test_id AND tick = f.tick AND chan = 18)
FROM frame f
ORDER BY f.test_id, f.tick;

DROP VIEW raw_samples;
DROP TABLE sample;
DROP TABLE frame;
ALTER TABLE frame_wide RENAME TO frame;

-- The old table's shape: one row per channel per frame.
CREATE VIEW sample (test_id, tick, chan, value) AS
	SELECT f.test_id, f.tick, c.id,
		CASE c.id
		WHEN 0 THEN f.stress_sp  WHEN 1 THEN f.stress   WHEN 2 THEN f.ramp_sp
		WHEN 3 THEN f.flow_sp    WHEN 4 THEN f.flow     WHEN 5 THEN f.pump_vol
		WHEN 6 THEN f.bpr_sp     WHEN 7 THEN f.p_in     WHEN 8 THEN f.p_out
		WHEN 9 THEN f.dp         WHEN 10 THEN f.temp_sp WHEN 11 THEN f.temp
		WHEN 12 THEN f.width_l   WHEN 13 THEN f.width_r WHEN 14 THEN f.stir_sp
		WHEN 15 THEN f.stir      WHEN 16 THEN f.fines_sp WHEN 17 THEN f.route_sp
		WHEN 18 THEN f.status
		END
	FROM frame f CROSS JOIN channel c NOT INDEXED;

-- The outside tools' way in: one row per channel per tick, by name.
CREATE VIEW raw_samples (test_id, stage_index, t_s, channel, value) AS
	SELECT f.test_id, f.stage_idx, f.t_s, c.name,
		CASE c.id
		WHEN 0 THEN f.stress_sp  WHEN 1 THEN f.stress   WHEN 2 THEN f.ramp_sp
		WHEN 3 THEN f.flow_sp    WHEN 4 THEN f.flow     WHEN 5 THEN f.pump_vol
		WHEN 6 THEN f.bpr_sp     WHEN 7 THEN f.p_in     WHEN 8 THEN f.p_out
		WHEN 9 THEN f.dp         WHEN 10 THEN f.temp_sp WHEN 11 THEN f.temp
		WHEN 12 THEN f.width_l   WHEN 13 THEN f.width_r WHEN 14 THEN f.stir_sp
		WHEN 15 THEN f.stir      WHEN 16 THEN f.fines_sp WHEN 17 THEN f.route_sp
		WHEN 18 THEN f.status
		END
	FROM frame f CROSS JOIN channel c NOT INDEXED;
