// flyby's report page: the frame player, the camera path in 3D, the view
// through the camera from the exact poses, the roll checks and the render's
// facts. Everything comes from the JSON in #flyby-data; three.js (the global
// THREE) draws the 3D views. `?frame=K` opens at frame K; `?silhouette`
// shows only the through-the-camera view at the frame's pixel size, the
// mesh flat white on black (what the browser test compares with the frame).
(function () {
  'use strict';
  const scriptStart = performance.now();
  const data = JSON.parse(document.getElementById('flyby-data').textContent);
  const params = new URLSearchParams(location.search);
  const silhouette = params.has('silhouette');
  const count = data.poses.length;
  const fps = data.fps;
  const intr = data.intrinsics;
  const aspect = intr.width / intr.height;
  const $ = (id) => document.getElementById(id);
  let frame = clampFrame(parseInt(params.get('frame') || '0', 10) || 0);
  let playing = false;

  function clampFrame(k) { return Math.min(count - 1, Math.max(0, k)); }
  function fmt(x, digits) { return x === null || x === undefined ? '—' : Number(x).toFixed(digits); }
  function el(tag, attrs, text) {
    const e = document.createElementNS(tag === 'svg' || attrs.svg ? 'http://www.w3.org/2000/svg' : 'http://www.w3.org/1999/xhtml', tag);
    for (const [k, v] of Object.entries(attrs)) if (k !== 'svg') e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    return e;
  }

  // ---- Geometry from the page's data ----
  function decode(base64, Type) {
    const bin = atob(base64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }
  const positions = new THREE.BufferAttribute(decode(data.mesh.positions, Float32Array), 3);
  const normals = data.mesh.normals ? new THREE.BufferAttribute(decode(data.mesh.normals, Float32Array), 3) : null;
  const groups = data.mesh.groups.map((g) => ({ albedo: g.albedo, index: new THREE.BufferAttribute(decode(g.indices, Uint32Array), 1) }));

  function meshObject(flat) {
    const object = new THREE.Group();
    for (const g of groups) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', positions);
      geometry.setIndex(g.index);
      if (normals) geometry.setAttribute('normal', normals); else geometry.computeVertexNormals();
      const material = flat
        ? new THREE.MeshBasicMaterial({ color: 0xffffff, side: THREE.DoubleSide })
        : facingViewer(new THREE.MeshLambertMaterial({ color: new THREE.Color().setRGB(g.albedo[0], g.albedo[1], g.albedo[2], THREE.LinearSRGBColorSpace), side: THREE.DoubleSide }));
      object.add(new THREE.Mesh(geometry, material));
    }
    return object;
  }

  // flyby shades both sides of a triangle with the normal turned towards
  // the viewer; scanned meshes have triangles wound against their vertex
  // normals, which three.js would shade from behind (dark specks).
  function facingViewer(material) {
    material.onBeforeCompile = (shader) => {
      shader.fragmentShader = shader.fragmentShader.replace(
        '#include <normal_fragment_begin>',
        '#include <normal_fragment_begin>\n\tnormal = dot( normal, vViewPosition ) < 0.0 ? -normal : normal;');
    };
    return material;
  }

  function lit(scene) {
    const sky = data.sky || [0.3, 0.3, 0.3];
    scene.add(new THREE.HemisphereLight(new THREE.Color().setRGB(sky[0], sky[1], sky[2], THREE.LinearSRGBColorSpace), 0x202020, 2.0));
    for (const l of data.lights) {
      const light = new THREE.DirectionalLight(new THREE.Color().setRGB(l.color[0], l.color[1], l.color[2], THREE.LinearSRGBColorSpace), l.intensity);
      light.position.set(l.direction[0], l.direction[1], l.direction[2]);
      scene.add(light);
    }
  }

  function background() {
    const b = data.background;
    return Array.isArray(b) ? new THREE.Color().setRGB(b[0], b[1], b[2], THREE.LinearSRGBColorSpace) : new THREE.Color(0x000000);
  }

  function poseCamera(camera, k) {
    const p = data.poses[k];
    camera.position.set(p.position[0], p.position[1], p.position[2]);
    const [w, x, y, z] = p.orientation;
    camera.quaternion.set(x, y, z, w);
    camera.updateMatrixWorld(true);
  }

  // Near and far planes that hold the object from every frame.
  const radius = data.mesh.radius;
  const distances = data.poses.map((p) => p.distance);
  const far = (Math.max(...distances) + radius) * 1.01;
  const near = Math.max((Math.min(...distances) - radius) * 0.99, far * 1e-4);

  // ---- The view through the camera ----
  const lookScene = new THREE.Scene();
  lookScene.background = silhouette ? new THREE.Color(0x000000) : background();
  lookScene.add(meshObject(silhouette));
  if (!silhouette) lit(lookScene);
  const lookCamera = new THREE.PerspectiveCamera(intr.fov_y_deg, aspect, near, far);
  const lookRenderer = new THREE.WebGLRenderer({ antialias: !silhouette, preserveDrawingBuffer: true });
  lookRenderer.domElement.id = 'look-canvas';
  $('look-box').appendChild(lookRenderer.domElement);

  // ---- The camera path in 3D ----
  // Built when it first scrolls into view: a second WebGL context and its
  // shaders cost as much as the first view, which the page shows at once.
  const pathScene = new THREE.Scene();
  let pathCamera = null, pathRenderer = null, controls = null, frustum = null, frustumCamera = null, marker = null;
  function startPathView() {
    if (pathRenderer) return;
    pathScene.background = new THREE.Color(0x101216);
    pathScene.add(meshObject(false));
    lit(pathScene);
    const curve = new THREE.BufferGeometry().setFromPoints(data.path.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
    pathScene.add(new THREE.Line(curve, new THREE.LineBasicMaterial({ color: 0x6ea0ff })));
    const framesAt = new THREE.BufferGeometry().setFromPoints(data.poses.map((p) => new THREE.Vector3(p.position[0], p.position[1], p.position[2])));
    pathScene.add(new THREE.Points(framesAt, new THREE.PointsMaterial({ color: 0x9fb8e8, size: 3, sizeAttenuation: false })));
    for (const k of data.keyframes) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.05, 16, 12), new THREE.MeshBasicMaterial({ color: 0xffb000 }));
      s.position.set(k[0], k[1], k[2]);
      pathScene.add(s);
    }
    frustumCamera = new THREE.PerspectiveCamera(intr.fov_y_deg, aspect, radius * 0.1, 1);
    frustum = new THREE.CameraHelper(frustumCamera);
    pathScene.add(frustum);
    marker = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.06, 16, 12), new THREE.MeshBasicMaterial({ color: 0xff4060 }));
    pathScene.add(marker);
    const reach = Math.max(...data.path.map((p) => Math.hypot(p[0], p[1], p[2])), radius);
    pathCamera = new THREE.PerspectiveCamera(45, 16 / 9, reach * 0.01, reach * 20);
    pathCamera.position.set(reach * 0.95, reach * 0.75, reach * 1.1);
    pathRenderer = new THREE.WebGLRenderer({ antialias: true });
    $('path-box').appendChild(pathRenderer.domElement);
    controls = new THREE.OrbitControls(pathCamera, pathRenderer.domElement);
    controls.target.set(0, 0, 0);
    controls.update();
    controls.addEventListener('change', () => pathRenderer.render(pathScene, pathCamera));
    layout();
  }
  if (!silhouette) {
    new IntersectionObserver((entries, observer) => {
      if (entries.some((e) => e.isIntersecting)) { observer.disconnect(); startPathView(); }
    }).observe($('path-box'));
  }

  function layout() {
    if (silhouette) {
      // The frame's own pixels, one to one, for the browser test.
      lookRenderer.setPixelRatio(1);
      lookRenderer.setSize(intr.width, intr.height);
    } else {
      const box = $('look-box');
      const w = box.clientWidth;
      box.style.height = (w / aspect) + 'px';
      $('frame-box').style.height = (w / aspect) + 'px';
      lookRenderer.setPixelRatio(window.devicePixelRatio);
      lookRenderer.setSize(w, w / aspect);
      const pbox = $('path-box');
      const pw = pbox.clientWidth, ph = Math.max(240, Math.min(pw * 9 / 16, 560));
      pbox.style.height = ph + 'px';
      if (pathRenderer) {
        pathRenderer.setPixelRatio(window.devicePixelRatio);
        pathRenderer.setSize(pw, ph);
        pathCamera.aspect = pw / ph;
        pathCamera.updateProjectionMatrix();
      }
    }
    draw();
  }

  // ---- Frames on disk ----
  const files = data.frame_files; // null for a scene with no render
  // A frame's address relative to the page: each part percent-encoded, so
  // that '#', '?' or '%' in a folder's name stay part of the path.
  const url = (file) => file.split('/').map(encodeURIComponent).join('/');
  // Browsers decode PNG, not EXR.
  const shows = (f) => f.state === 'ok' && !/\.exr$/i.test(f.file);
  const images = [];
  if (!files) {
    $('rendered-view').hidden = true;
  } else if (!silhouette) {
    // Preload after the first paint, so that playback does not wait on the disk.
    setTimeout(() => files.forEach((f, k) => { if (shows(f)) { images[k] = new Image(); images[k].src = url(f.file); } }), 0);
  }

  // ---- Plots ----
  const plots = [];
  function plot(title, series, limit, unit, note) {
    const W = 420, H = 150, L = 46, R = 8, T = 8, B = 22;
    const wrap = el('div', { class: 'plot' });
    wrap.appendChild(el('h3', {}, title));
    const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': title });
    let lo = 0, hi = 0;
    for (const s of series) for (const v of s.values) if (v !== null && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (limit !== null && limit !== undefined) { hi = Math.max(hi, limit); lo = Math.min(lo, series.some((s) => s.signed) ? -limit : 0); }
    // Rounding noise about zero (1e-15) reads as zero.
    const tiny = 1e-9 * Math.max(Math.abs(lo), Math.abs(hi));
    if (Math.abs(lo) < tiny) lo = 0;
    if (Math.abs(hi) < tiny) hi = 0;
    if (hi === lo) hi = lo + 1;
    const x = (k) => L + (W - L - R) * (count > 1 ? k / (count - 1) : 0.5);
    const y = (v) => T + (H - T - B) * (1 - (v - lo) / (hi - lo));
    svg.appendChild(el('line', { svg: 1, class: 'axis', x1: L, x2: W - R, y1: y(0), y2: y(0) }));
    svg.appendChild(el('line', { svg: 1, class: 'axis', x1: L, x2: L, y1: T, y2: H - B }));
    const tick = (v) => String(Number(v.toPrecision(2)));
    svg.appendChild(el('text', { svg: 1, x: L - 4, y: T + 8, 'text-anchor': 'end' }, tick(hi)));
    svg.appendChild(el('text', { svg: 1, x: L - 4, y: H - B, 'text-anchor': 'end' }, tick(lo)));
    svg.appendChild(el('text', { svg: 1, x: L, y: H - 6 }, '0'));
    svg.appendChild(el('text', { svg: 1, x: W - R, y: H - 6, 'text-anchor': 'end' }, `frame ${count - 1}`));
    svg.appendChild(el('text', { svg: 1, x: (L + W) / 2, y: H - 6, 'text-anchor': 'middle' }, unit));
    if (limit !== null && limit !== undefined) {
      for (const v of series.some((s) => s.signed) ? [limit, -limit] : [limit]) {
        svg.appendChild(el('line', { svg: 1, class: 'limit', x1: L, x2: W - R, y1: y(v), y2: y(v) }));
      }
    }
    for (const s of series) {
      const pts = s.values.map((v, k) => (v === null || !Number.isFinite(v) ? null : `${x(k).toFixed(1)},${y(v).toFixed(1)}`)).filter((p) => p);
      svg.appendChild(el('polyline', { svg: 1, points: pts.join(' '), fill: 'none', stroke: s.color, 'stroke-width': 1.5 }));
    }
    const m = el('line', { svg: 1, class: 'marker', x1: x(0), x2: x(0), y1: T, y2: H - B });
    svg.appendChild(m);
    wrap.appendChild(svg);
    const legend = series.map((s) => `<span style="color:${s.color}">━</span> ${s.name}`).join(' · ');
    const p = el('p', { class: 'note' });
    p.innerHTML = legend + (limit !== null && limit !== undefined ? ` · <span style="color:var(--bad)">╌</span> limit ${limit}°` : '') + (note ? ` · ${note}` : '');
    wrap.appendChild(p);
    $('plots').appendChild(wrap);
    plots.push({ marker: m, x });
  }

  const poseCheck = data.checks.poses;
  const imageCheck = data.checks.images;
  const perFrame = (check, key) => {
    const out = new Array(count).fill(null);
    if (check) for (const f of check.frames) if (f.frame < count && f[key] !== undefined) out[f.frame] = f[key];
    return out;
  };
  const spinSeries = [{ name: 'from the poses', values: perFrame(poseCheck, 'spin_deg'), color: '#2e6fd8', signed: true }];
  if (imageCheck) spinSeries.push({ name: 'from the images', values: perFrame(imageCheck, 'spin_deg'), color: '#d35400', signed: true });
  // Frames of a moving camera measured without depth: the tracks' figure, or the picture's unchecked.
  const withoutDepth = imageCheck ? imageCheck.frames.filter((f) => f.spin_method === 'camera' || f.spin_method === 'picture-unchecked').length : 0;
  plot('Spin about the view axis, per frame', spinSeries, poseCheck.thresholds.max_spin_deg ?? (imageCheck ? imageCheck.thresholds.max_spin_deg : null), 'degrees per frame',
    withoutDepth ? 'frames without depth read to hundredths of a degree on a moving camera over detailed surfaces, to tenths or worse over smooth ones' : '');
  if (poseCheck.thresholds.max_extra_spin_deg !== undefined) {
    // What check-roll holds a least-spin path to: its spin beyond the roll the path means to add.
    const extra = poseCheck.frames.map((f) => (f.intended_spin_deg === undefined ? null : f.spin_deg - f.intended_spin_deg));
    plot('Spin beyond what the path means to turn', [{ name: 'from the poses', values: extra, color: '#2e6fd8', signed: true }], poseCheck.thresholds.max_extra_spin_deg, 'degrees per frame');
  }
  const tiltSeries = [{ name: 'from the poses', values: perFrame(poseCheck, 'tilt_deg'), color: '#1e8449', signed: true }];
  if (imageCheck && imageCheck.frames.some((f) => f.tilt_deg !== undefined)) tiltSeries.push({ name: 'from the images', values: perFrame(imageCheck, 'tilt_deg'), color: '#d35400', signed: true });
  plot('Horizon tilt', tiltSeries, poseCheck.thresholds.max_tilt_deg, 'degrees');
  plot('Aim error (view axis to the object)', [{ name: 'from the poses', values: perFrame(poseCheck, 'aim_error_deg'), color: '#8e44ad' }], poseCheck.thresholds.max_aim_deg, 'degrees');

  if (data.render && data.render.runs.length) {
    const seconds = new Array(count).fill(null);
    for (const run of data.render.runs) for (const t of run.frames) if (t.frame < count) seconds[t.frame] = t.render_s;
    plot('Render time per frame', [{ name: 'seconds', values: seconds, color: '#7f8c8d' }], null, 'seconds', 'frames this folder\'s runs rendered');
  }

  // ---- Header, verdicts and facts ----
  function verdict(name, check) {
    const li = el('li', {});
    const state = check.ok ? 'pass' : check.inconclusive ? 'inconclusive' : 'fail';
    li.className = state;
    li.dataset.verdict = state;
    li.id = 'verdict-' + name.replace(/\W+/g, '-').toLowerCase();
    li.textContent = `check-roll ${name}: ${state.toUpperCase()}`;
    const why = check.violations.map((v) => `${v.measure} ${fmt(v.value_deg, 4)}° > ${v.limit_deg}°` + (v.frame !== undefined ? ` at frame ${v.frame}` : ''));
    // The first reason in the line itself, every reason on hover.
    if (why.length) {
      li.textContent += ` (${why[0]}${why.length > 1 ? `, and ${why.length - 1} more` : ''})`;
      li.title = why.join('\n');
    }
    $('verdicts').appendChild(li);
  }
  $('title').textContent = data.title;
  document.title = `${data.title} · flyby report`;
  $('summary').innerHTML = '';
  $('summary').append(`${count} frames at ${fps} fps (${fmt(count / fps, 2)} s), ${intr.width}×${intr.height}, vertical field of view ${fmt(intr.fov_y_deg, 2)}°`);
  $('summary').dataset.frames = count;
  $('summary').dataset.fps = fps;
  verdict('on the poses', poseCheck);
  if (imageCheck) {
    verdict('on the images', imageCheck);
    // Said where the verdict is read: without depth, a moving camera's spin is rough.
    const withDepth = imageCheck.frames.some((f) => f.spin_method === 'depth');
    if (withoutDepth) $('verdicts').appendChild(el('li', { class: 'note' }, `${withoutDepth} frames were measured without depth, from point tracks or the whole picture, which on a moving camera read to hundredths of a degree over detailed surfaces and to tenths or worse over smooth ones: ` +
      (withDepth ? 'their depth did not align with the next frame\'s (frames far apart, or little in common); more frames along the path make smaller steps' : 'render EXR or dataset passes for the camera\'s own turn')));
  }
  else if (data.checks.images_note) $('verdicts').appendChild(el('li', {}, `check-roll on the images: ${data.checks.images_note}`));

  const facts = [];
  const add = (k, v) => facts.push([k, v]);
  add('scene', data.scene.file);
  if (data.scene.overrides.length) add('overrides', data.scene.overrides.map((o) => '--set ' + o).join(' '));
  add('flyby', data.flyby_version);
  const r = data.render;
  if (r) {
    add('frames on disk', `${r.verify.ok_frames} of ${count}` + (r.verify.missing.length ? `; missing ${r.verify.missing_text}` : '') + (r.verify.stale.length ? `; stale ${r.verify.stale_text}` : '') + (r.verify.corrupt.length ? `; corrupt ${r.verify.corrupt_text}` : ''));
    add('verify', r.verify.ok ? 'every frame is there and carries the scene\'s fingerprint' : data.texts.not_verified);
    add('resolution', `${r.settings.width}×${r.settings.height}, ${r.settings.samples} samples per pixel, estimator ${r.settings.estimator}`);
    add('format', r.format);
    const runs = r.runs;
    const timings = runs.flatMap((run) => run.frames);
    if (timings.length) {
      const total = timings.reduce((a, t) => a + t.render_s, 0);
      const rates = timings.map((t) => t.mrays_per_s);
      add('frame time', `mean ${fmt(total / timings.length, 3)} s, slowest ${fmt(Math.max(...timings.map((t) => t.render_s)), 3)} s, over ${timings.length} frames`);
      add('ray rate', `mean ${fmt(rates.reduce((a, b) => a + b, 0) / rates.length, 1)} Mrays/s`);
    }
    for (const run of runs) {
      add(runs.length > 1 ? `run, shard ${run.shard}` : 'run', `${fmt(run.wall_s, 1)} s wall on ${run.host}` + (run.cpu ? ` (${run.cpu})` : '') + `, ${run.threads} threads, ${run.frames.length} frames rendered`);
    }
    if (!runs.length) add('timing', 'not recorded (rendered by an older flyby)');
    add('fingerprint', r.fingerprint_frame0 || '—');
    add('shards', r.shards);
  } else {
    add('render', data.texts.no_render);
  }
  add('camera path', `${fmt(data.path_facts.length, 3)} scene units long, closest approach ${fmt(data.path_facts.closest, 3)}` + (data.path_facts.closed ? ', closed' : ''));
  const table = $('facts');
  for (const [k, v] of facts) {
    const tr = el('tr', {});
    tr.appendChild(el('th', {}, k));
    tr.appendChild(el('td', {}, String(v)));
    table.appendChild(tr);
  }

  // ---- The frame strip: missing and stale frames as gaps ----
  const scrub = $('scrub');
  scrub.max = count - 1;
  const strip = $('frame-strip');
  for (let k = 0; k < count; k++) {
    const s = el('span', {});
    s.className = files ? files[k].state : 'none';
    s.title = files ? `frame ${k}: ${files[k].state}` : `frame ${k}`;
    strip.appendChild(s);
  }

  // ---- Drawing a frame ----
  function draw() {
    poseCamera(lookCamera, frame);
    lookRenderer.render(lookScene, lookCamera);
    if (pathRenderer) {
      const p = data.poses[frame];
      poseCamera(frustumCamera, frame);
      frustumCamera.far = p.distance;
      frustumCamera.updateProjectionMatrix();
      frustum.update();
      marker.position.set(p.position[0], p.position[1], p.position[2]);
      pathRenderer.render(pathScene, pathCamera);
    }
  }

  function show(k) {
    frame = clampFrame(k);
    scrub.value = frame;
    const p = data.poses[frame];
    const label = $('frame-label');
    label.textContent = `frame ${frame} / ${count - 1} · ${fmt(p.time_s, 2)} s`;
    label.dataset.frame = frame;
    if (files) {
      const f = files[frame];
      const img = $('frame-img');
      const gap = $('frame-gap');
      if (shows(f)) {
        img.src = url(f.file);
        img.alt = `frame ${frame}`;
        img.dataset.frame = frame;
        img.hidden = false;
        gap.hidden = true;
      } else {
        img.hidden = true;
        img.removeAttribute('src');
        img.dataset.frame = '';
        gap.hidden = false;
        gap.textContent = f.state === 'ok'
          ? `frame ${frame}: ${f.file} is EXR, which a browser does not show; the view beside it plays the move`
          : `frame ${frame}: ${f.state} (${f.file})`;
      }
    }
    for (const pl of plots) {
      pl.marker.setAttribute('x1', pl.x(frame));
      pl.marker.setAttribute('x2', pl.x(frame));
    }
    draw();
  }

  // ---- Playing ----
  let last = 0, carry = 0;
  function tick(now) {
    if (!playing) return;
    if (last) carry += (now - last) / 1000 * fps;
    last = now;
    if (carry >= 1) {
      const steps = Math.floor(carry);
      carry -= steps;
      show((frame + steps) % count);
    }
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    $('play').textContent = on ? '❚❚' : '▶';
    $('play').setAttribute('aria-label', on ? 'Pause' : 'Play');
    if (on) { last = 0; carry = 0; requestAnimationFrame(tick); }
  }
  $('play').addEventListener('click', () => setPlaying(!playing));
  scrub.addEventListener('input', () => { setPlaying(false); show(parseInt(scrub.value, 10)); });
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
    if (e.key === 'ArrowRight') { setPlaying(false); show(frame + 1); e.preventDefault(); }
    else if (e.key === 'ArrowLeft') { setPlaying(false); show(frame - 1); e.preventDefault(); }
    else if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
    else if (e.key === 'Home') { setPlaying(false); show(0); e.preventDefault(); }
    else if (e.key === 'End') { setPlaying(false); show(count - 1); e.preventDefault(); }
  });
  window.addEventListener('resize', layout);

  if (silhouette) document.body.classList.add('silhouette');
  document.body.dataset.setupMs = performance.now().toFixed(0);
  layout();
  show(frame);
  document.body.dataset.scriptMs = scriptStart.toFixed(0);
  document.body.dataset.readyMs = performance.now().toFixed(0);
  document.body.dataset.ready = 'true';
})();
