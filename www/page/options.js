// Main thread: the analysis options read from the form (only what the user set goes to the engine, whose own
// types check it and fill the defaults), the fit's τ range, and settings files.

import { ui } from './dom.js';
import { renderSteps } from './preprocess.js';
import { parseSteps } from '../shared/preprocess.js';

/** A column given as text: an index when it is a whole number, else a header name. */
export function columnRef(text) {
  const t = text.trim();
  return /^\d+$/.test(t) ? Number(t) : t;
}

/** The explicit τ grid: whole numbers ≥ 1 separated by commas or spaces. */
function mList(text) {
  const parts = text.split(/[\s,;]+/).filter((p) => p !== '');
  if (parts.length === 0) throw new Error('option m list: give at least one averaging factor m, e.g. "1, 10, 100"');
  return parts.map((p) => {
    const m = Number(p);
    if (!Number.isInteger(m) || m < 1) throw new Error(`option m list: "${p}" is not a whole number ≥ 1`);
    return m;
  });
}

export function readOptions() {
  const number = (input, name, integer) => {
    const v = Number(input.value);
    if (input.value.trim() === '' || !Number.isFinite(v) || (integer && !Number.isInteger(v))) {
      throw new Error(`option ${name}: "${input.value}" is not ${integer ? 'a whole number' : 'a number'}`);
    }
    return v;
  };
  const columns = (ui.column.value.trim() || '0').split(',').map(columnRef);
  if (columns.some((c) => c === '')) throw new Error(`option column: "${ui.column.value}" has an empty entry`);
  const units = ui.units.value.trim() === '' ? null : ui.units.value.split(',').map((u) => u.trim());
  const temperature = ui.temperature.value.trim() === '' ? null : columnRef(ui.temperature.value);
  const bag = !ui.topicBox.hidden;
  return {
    tau0: number(ui.tau0, 'τ0', false),
    window: number(ui.window, 'window', true),
    step: number(ui.step, 'step', true),
    taus: ui.taus.value === 'list' ? mList(ui.mList.value) : ui.taus.value,
    gaps: ui.gaps.value,
    columns,
    timeColumn: ui.timeColumn.value.trim() === '' ? null : columnRef(ui.timeColumn.value),
    format: ui.format.value,
    channels: number(ui.channels, 'channels', true),
    input: ui.input.value,
    estimator: ui.estimator.value,
    curves: [ui.curveHvar, ui.curveMvar].filter((b) => b.checked).map((b) => b.value),
    entry: ui.entryBox.hidden ? null : ui.entry.value,
    units: units && (units.length === 1 ? units[0] : units),
    temperature,
    preprocess: parseSteps(ui.preprocess.value),
    topic: bag && ui.topic.value ? ui.topic.value : null,
    // A bag's or MCAP file's thermometer joins as its column "temperature".
    temperatureTopic: bag && temperature === TEMPERATURE_COLUMN && ui.topic.dataset.temperatureTopic ? ui.topic.dataset.temperatureTopic : null,
  };
}

// The column a bag's or MCAP file's sensor_msgs/Temperature topic becomes, and the six of its sensor_msgs/Imu.
export const TEMPERATURE_COLUMN = 'temperature';
export const IMU_COLUMNS = 'gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z';

const ACCEL_UNITS = ['g', 'mg', 'ug', 'm/s2'];
/** What a unit says a channel is: an accelerometer, or a gyro (any rate, dimensionless included). */
/** @type {(unit: string) => 'gyro' | 'accel'} */
export const kindOfUnit = (unit) => (ACCEL_UNITS.includes(unit) ? 'accel' : 'gyro');

/** The fit's τ range from its two fields: null for every τ; an empty field leaves that end open. */
export function fitRange() {
  const end = (input, open) => {
    const text = input.value.trim();
    if (text === '') return open;
    const v = Number(text);
    if (!Number.isFinite(v) || v <= 0) throw new Error(`option fit τ range: "${text}" is not a positive number of seconds`);
    return v;
  };
  const [lo, hi] = [end(ui.fitLo, Number.MIN_VALUE), end(ui.fitHi, Infinity)];
  if (lo === Number.MIN_VALUE && hi === Infinity) return null;
  if (lo > hi) throw new Error(`option fit τ range: from ${lo} s to ${hi} s is empty (the first must not exceed the second)`);
  return [lo, hi];
}

// The option controls, as "Export settings" saves them and "Load settings" restores them.
const SETTINGS = ['format', 'column', 'units', 'temperature', 'timeColumn', 'channels', 'input', 'unit', 'tau0', 'window', 'step', 'taus', 'mList', 'gaps', 'estimator', 'preprocess', 'fitLo', 'fitHi'];
export const SETTINGS_VERSION = 1;

/** The option controls' values, by setting name. */
export function currentSettings() {
  return Object.fromEntries(SETTINGS.map((k) => [k, ui[k].value]));
}

/** The settings of a file "Export settings" wrote. */
export function parseSettings(text) {
  let settings;
  try {
    settings = JSON.parse(text);
  } catch (e) {
    throw new Error(`settings file: not JSON (${e.message})`);
  }
  if (!settings || settings.davarSettings !== SETTINGS_VERSION) throw new Error(`settings file: "davarSettings": ${SETTINGS_VERSION} is missing; is this a davar settings file?`);
  const { davarSettings, ...values } = settings;
  return values;
}

/** Sets the option controls; anything unknown or out of the choices is refused with its name, changing nothing. */
export function applySettings(settings) {
  const entries = Object.entries(settings);
  for (const [key, value] of entries) {
    if (!SETTINGS.includes(key)) throw new Error(`settings file: unknown setting "${key}"`);
    if (typeof value !== 'string') throw new Error(`settings file: "${key}" must be a string (got ${JSON.stringify(value)})`);
    const field = ui[key];
    if (field.tagName === 'SELECT' && ![...field.options].some((o) => o.value === value)) {
      throw new Error(`settings file: "${key}" is "${value}", which is not one of ${[...field.options].map((o) => o.value).join(', ')}`);
    }
  }
  if ('preprocess' in settings) parseSteps(settings.preprocess);
  for (const [key, value] of entries) ui[key].value = value;
  ui.mList.disabled = ui.taus.value !== 'list';
  renderSteps();
}

/** The fit range, or every τ when its fields do not make one (the page says why). */
export function safeFitRange() {
  try {
    return fitRange();
  } catch (e) {
    return null;
  }
}
