// Types of the custom element (`davar/element`), which registers <davar-surface>.
import type { AllanResult } from './bundler/davar.js';
import type { AnalysisEvent, AnalysisOptions, DoneEvent, MetaEvent, OverallEvent, ProgressEvent, WindowsEvent } from './stream.js';

/** The first channel's results so far: its windows joined, the grid, and the whole-record curve. */
export interface SurfaceResults extends Pick<WindowsEvent, "k" | "tCentre" | "avar" | "termsValid" | "coefficients" | "errors"> {
  m: Uint32Array | null;
  tau: Float64Array | null;
  overall: AllanResult | null;
}

export declare class DavarSurface extends HTMLElement {
  /** The analysis options read from the attributes tau0, window, step (these three required), taus, gaps, column, time-column, format, channels, input. */
  readonly options: AnalysisOptions;
  /** Analyses a File or Blob; resolves with the first channel's results. */
  analyse(file: Blob): Promise<SurfaceResults>;
  /** Stops the analysis in progress (its promise rejects with an AbortError); what was computed stays drawn. */
  cancel(): void;
  windows(): SurfaceResults;
  draw(): void;
}

export interface DavarSurfaceEventMap extends HTMLElementEventMap {
  "davar-meta": CustomEvent<MetaEvent>;
  "davar-windows": CustomEvent<WindowsEvent>;
  "davar-overall": CustomEvent<OverallEvent>;
  "davar-progress": CustomEvent<ProgressEvent>;
  "davar-done": CustomEvent<DoneEvent>;
  "davar-error": CustomEvent<{ message: string }>;
}

declare global {
  interface HTMLElementTagNameMap {
    "davar-surface": DavarSurface;
  }
}

export type { AnalysisEvent };
