// Writes tests/geomag/data/geomagnetism-0.2.0-fixture.csv: the WMM field evaluated by an
// independent implementation, the npm package geomagnetism 0.2.0 (Apache-2.0; a JavaScript
// port of NOAA's WMM C software, github.com/naturalatlas/geomagnetism), at 120
// pseudo-random points (fixed seed) over the globe and both models' intervals. Run once;
// the CSV is committed, so CI needs neither node nor the network.
//
//   npm pack geomagnetism@0.2.0 && tar xzf geomagnetism-0.2.0.tgz
//   node tests/geomag/tools/make_fixture.js ./package > tests/geomag/data/geomagnetism-0.2.0-fixture.csv
//
// Each model is built from its own coefficient file (not chosen by the package's release-date
// rule), and each date is given so that the package's decimal year (year + ms since Jan 1 /
// 365 days) is exactly the one written in the CSV. Height: km above the WGS-84 ellipsoid.
'use strict';
const path = require('path');
const pkg = path.resolve(process.argv[2] || './package');
const Model = require(path.join(pkg, 'lib/model.js'));
const version = require(path.join(pkg, 'package.json')).version;

// Park-Miller minimal standard generator: reproducible without any dependency.
let seed = 20260101;
function rnd() {
  seed = (seed * 16807) % 2147483647;
  return (seed - 1) / 2147483646;
}

const models = [
  { name: 'WMM2020', file: 'data/wmm-2020.json', first: 2020.0, last: 2024.9 },
  { name: 'WMM2025', file: 'data/wmm-2025.json', first: 2025.0, last: 2029.85 },
];
const perModel = 60;

console.log(`# geomagnetism ${version} (npm), lib/model.js, evaluated by tests/geomag/tools/make_fixture.js`);
console.log('model,decimal_year,height_km,lat_deg,lon_deg,x_nT,y_nT,z_nT,h_nT,f_nT,incl_deg,decl_deg');
for (const m of models) {
  const base = new Model(require(path.join(pkg, m.file)));
  for (let i = 0; i < perModel; ++i) {
    // Latitude uniform in sin(lat) (uniform over the sphere), capped at 88 deg; a few
    // fixed points at the interval ends.
    const lat = Math.max(-88, Math.min(88, Math.asin(2 * rnd() - 1) * 180 / Math.PI));
    const lon = -180 + 360 * rnd();
    const height_km = i % 5 === 0 ? 100 * rnd() : -0.5 + 3 * rnd();
    let year = m.first + (m.last - m.first) * rnd();
    if (i === 0) year = m.first;
    if (i === 1) year = m.last;
    year = Math.round(year * 1e6) / 1e6;
    const yi = Math.floor(year);
    const date = new Date(Date.UTC(yi) + (year - yi) * 1000 * 3600 * 24 * 365);
    const e = base.getTimedModel(date).point([lat, lon, height_km]);
    const f = (v, d) => v.toFixed(d);
    console.log([m.name, f(year, 6), f(height_km, 6), f(lat, 6), f(lon, 6), f(e.x, 4), f(e.y, 4),
      f(e.z, 4), f(e.h, 4), f(e.f, 4), f(e.incl, 6), f(e.decl, 6)].join(','));
  }
}
