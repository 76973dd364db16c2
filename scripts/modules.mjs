// The page's and the package's ES modules bundled by esbuild, with the import graph checked: a cycle between our
// own modules fails the build (scripts/build-dist.mjs, scripts/build-npm.mjs).
import { build } from 'esbuild';

/**
 * The import cycles among the bundled files, read from an esbuild metafile: each as the list of files around it.
 * @param {{ inputs: Record<string, { imports: { path: string, external?: boolean }[] }> }} metafile
 * @returns {string[][]}
 */
export function importCycles(metafile) {
  const edges = new Map(Object.entries(metafile.inputs).map(([file, { imports }]) => [file, imports.filter((i) => !i.external).map((i) => i.path)]));
  const cycles = [];
  const state = new Map(); // 1: on the current path, 2: done
  const path = [];
  const visit = (file) => {
    state.set(file, 1);
    path.push(file);
    for (const next of edges.get(file) || []) {
      if (state.get(next) === 1) cycles.push([...path.slice(path.indexOf(next)), next]);
      else if (!state.has(next)) visit(next);
    }
    path.pop();
    state.set(file, 2);
  };
  for (const file of edges.keys()) if (!state.has(file)) visit(file);
  return cycles;
}

/**
 * Bundles with esbuild (options as its build API's) and resolves to its result; rejects on an import cycle.
 * @param {import('esbuild').BuildOptions} options
 */
export async function bundle(options) {
  const result = await build({ bundle: true, target: 'es2022', charset: 'utf8', logLevel: 'warning', ...options, metafile: true });
  const cycles = importCycles(result.metafile);
  if (cycles.length) throw new Error(`import cycle: ${cycles.map((c) => c.join(' → ')).join('; ')}`);
  return result;
}
