-- 006_scene_text.sql -- a simulated test carries its scene.
--
-- A test on the virtual rig is defined by its recipe, its rig config and
-- its scene file.  The recipe and config text were stored from the start;
-- the scene was stored only by path, so a report of an old test re-ran the
-- model with whatever the file says today, and a replay could not know the
-- sample it replays.  scene_text is the scene as it was loaded at the
-- start of the test: its own text and the text of every base it names
-- (scene.h: scene_bundle), which scene_load_text reads with no file.
-- scene_hash is a 64-bit FNV-1a of scene_text, 16 hex digits, so that two
-- tests can be compared (same scene?) without reading the text.  The
-- software version was already in test.software_version.
--
-- NULL in both for a hardware test, and for every test written before this
-- migration: a report of such a test says the scene came from disk.

ALTER TABLE test ADD COLUMN scene_text TEXT;
ALTER TABLE test ADD COLUMN scene_hash TEXT
	CHECK (scene_hash IS NULL OR length(scene_hash) = 16);
