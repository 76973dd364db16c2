// Service worker, registered when the page is served over http(s): it keeps every file of the page in a cache, so
// that once visited the page opens and works with no network. The cache name carries the build's digest
// (written by scripts/build-dist.mjs), so a new build replaces the old files.
'use strict';
const CACHE = 'davar-BUILD_DIGEST';
// Every file of the page (written by scripts/build-dist.mjs from the page's own list).
const FILES = BUILD_FILES;

self.addEventListener('install', (event) => {
  event.waitUntil(caches.open(CACHE).then((cache) => cache.addAll(FILES)).then(() => self.skipWaiting()));
});

self.addEventListener('activate', (event) => {
  event.waitUntil(caches.keys()
    .then((keys) => Promise.all(keys.filter((k) => k.startsWith('davar-') && k !== CACHE).map((k) => caches.delete(k))))
    .then(() => self.clients.claim()));
});

// Cache first: the page's files never change within a build.
self.addEventListener('fetch', (event) => {
  if (event.request.method !== 'GET') return;
  event.respondWith(caches.match(event.request, { ignoreSearch: true }).then((hit) => hit || fetch(event.request)));
});
