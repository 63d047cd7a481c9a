// Run-event names, read from the schema the C++ tests check the executor's events against
// (web/schema/run_events.schema.json, bundled into app.js by esbuild; the server also serves it
// as /schema/run_events.schema.json). RunEvent.STAGE_STARTED is the name stage_started: one key
// per name the schema lists; tests/pipeline/test_run_events.cpp checks that every RunEvent key the
// front end uses is one of them and that no event name is spelled out in the front end.
import schema from '../schema/run_events.schema.json';

export const runEventsSchema = schema;

export const RunEvent = Object.freeze(
  Object.fromEntries(schema.properties.event.enum.map((name) => [name.toUpperCase(), name])),
);
