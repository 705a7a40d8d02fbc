// The script of a `sera report` page: draws every plot as inline SVG from
// the JSON of the page's sera-data block (type application/json), with no
// library and no request. Every text that came from a run folder enters the
// page through textContent or setAttribute, never through innerHTML, so a
// name that holds markup shows as text.
(function () {
  'use strict';
  var started = performance.now();
  var D = JSON.parse(document.getElementById('sera-data').textContent);
  var parsed = performance.now();
  var SVG = 'http://www.w3.org/2000/svg';
  var COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2', '#17becf', '#7f7f7f', '#bcbd22'];

  // --- DOM helpers ---------------------------------------------------------
  function h(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) for (var k in attrs) if (attrs[k] !== undefined && attrs[k] !== null) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }
  function add(parent, child) { parent.appendChild(child); return child; }
  function s(tag, attrs, parent) {
    var e = document.createElementNS(SVG, tag);
    if (attrs) for (var k in attrs) if (attrs[k] !== undefined && attrs[k] !== null) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function stext(parent, x, y, text, attrs) {
    var a = attrs || {};
    a.x = x; a.y = y;
    var t = s('text', a, parent);
    t.textContent = String(text);
    return t;
  }
  function num(text) {
    if (text === null || text === undefined || text === '') return NaN;
    var v = Number(text);
    return isFinite(v) ? v : NaN;
  }
  function fmt(v) {
    if (v === null || v === undefined || v === '' || (typeof v === 'number' && !isFinite(v))) return '–';
    if (typeof v !== 'number') return String(v);
    if (v === 0) return '0';
    var a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) return Number(v.toPrecision(3)).toExponential();
    return String(Number(v.toPrecision(4)));
  }
  function section(title, id) {
    var sec = add(document.getElementById('content'), h('section', { id: id }));
    add(sec, h('h2', null, title));
    return sec;
  }
  function para(parent, text, cls) { return add(parent, h('p', cls ? { 'class': cls } : null, text)); }
  // A picture inside a folded <details> is made when it is first opened, so
  // that decoding it never holds up the page's load.
  function image(parent, name, caption) {
    if (!D.images || !D.images[name]) return;
    if (parent.tagName === 'DETAILS' && !parent.open) {
      var later = function () {
        if (!parent.open) return;
        parent.removeEventListener('toggle', later);
        image(parent, name, caption);
      };
      parent.addEventListener('toggle', later);
      return;
    }
    var fig = add(parent, h('figure'));
    add(fig, h('img', { src: D.images[name], alt: name }));
    add(fig, h('figcaption', null, caption || name));
  }

  // --- axes and scales -----------------------------------------------------
  function niceTicks(lo, hi, n) {
    if (!(hi > lo)) return [lo];
    var step = Math.pow(10, Math.floor(Math.log10((hi - lo) / n)));
    var err = (hi - lo) / n / step;
    if (err >= 7.5) step *= 10; else if (err >= 3.5) step *= 5; else if (err >= 1.5) step *= 2;
    var out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
  function logTicks(lo, hi) {
    var out = [];
    for (var e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); ++e) {
      var v = Math.pow(10, e);
      if (v >= lo * 0.999 && v <= hi * 1.001) out.push(v);
    }
    if (out.length < 2) return niceTicks(lo, hi, 4);
    return out;
  }
  function extent(values, log) {
    var lo = Infinity, hi = -Infinity;
    values.forEach(function (v) {
      if (isFinite(v) && (!log || v > 0)) { if (v < lo) lo = v; if (v > hi) hi = v; }
    });
    if (!isFinite(lo)) return log ? [0.1, 10] : [0, 1];
    if (log) {
      if (hi <= lo) { lo /= 2; hi *= 2; }
      var r = Math.pow(hi / lo, 0.05);
      return [lo / r, hi * r];
    }
    if (hi <= lo) { var d = Math.abs(lo) * 0.1 || 1; return [lo - d, hi + d]; }
    var pad = (hi - lo) * 0.05;
    return [lo - pad, hi + pad];
  }
  function wantsLog(values) {
    var pos = values.filter(function (v) { return isFinite(v) && v > 0; });
    if (pos.length < 2 || pos.length < values.filter(isFinite).length) return false;
    return Math.max.apply(null, pos) / Math.min.apply(null, pos) > 30;
  }
  // A plot frame: returns the svg, the inner group and the scales.
  function frame(parent, o) {
    var W = o.width || 460, H = o.height || 260, L = 62, R = 12, T = o.title ? 24 : 10, B = 40;
    var svg = s('svg', { width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, 'class': 'plot' }, null);
    parent.appendChild(svg);
    if (o.title) stext(svg, W / 2, 16, o.title, { 'text-anchor': 'middle', 'class': 'ptitle' });
    var x0 = o.x[0], x1 = o.x[1], y0 = o.y[0], y1 = o.y[1];
    function tr(v, a, b, p, q, log) {
      if (log) { v = Math.log10(v); a = Math.log10(a); b = Math.log10(b); }
      return p + (v - a) / (b - a) * (q - p);
    }
    var sx = function (v) { return tr(v, x0, x1, L, W - R, o.xlog); };
    var sy = function (v) { return tr(v, y0, y1, H - B, T, o.ylog); };
    var g = s('g', { 'class': 'axes' }, svg);
    s('rect', { x: L, y: T, width: W - L - R, height: H - T - B, 'class': 'frame' }, g);
    (o.noXTicks ? [] : o.xlog ? logTicks(x0, x1) : niceTicks(x0, x1, 6)).forEach(function (v) {
      var x = sx(v);
      s('line', { x1: x, x2: x, y1: T, y2: H - B, 'class': 'grid' }, g);
      stext(g, x, H - B + 14, fmt(v), { 'text-anchor': 'middle' });
    });
    (o.ylog ? logTicks(y0, y1) : niceTicks(y0, y1, 5)).forEach(function (v) {
      var y = sy(v);
      s('line', { x1: L, x2: W - R, y1: y, y2: y, 'class': 'grid' }, g);
      stext(g, L - 4, y + 4, fmt(v), { 'text-anchor': 'end' });
    });
    if (o.xlabel) stext(g, (L + W - R) / 2, H - 6, o.xlabel + (o.xlog ? ' (log)' : ''), { 'text-anchor': 'middle' });
    if (o.ylabel) stext(g, 12, (T + H - B) / 2, o.ylabel + (o.ylog ? ' (log)' : ''),
                        { 'text-anchor': 'middle', transform: 'rotate(-90 12 ' + (T + H - B) / 2 + ')' });
    var clip = 'c' + Math.random().toString(36).slice(2);
    var defs = s('defs', null, svg);
    s('rect', { x: L, y: T, width: W - L - R, height: H - T - B }, s('clipPath', { id: clip }, defs));
    var inner = s('g', { 'clip-path': 'url(#' + clip + ')' }, svg);
    return { svg: svg, g: inner, sx: sx, sy: sy, W: W, H: H, L: L, R: R, T: T, B: B };
  }
  function legend(parent, items) {
    var div = add(parent, h('div', { 'class': 'legend' }));
    items.forEach(function (it) {
      var span = add(div, h('span'));
      var sw = add(span, h('i', { style: 'border-color:' + it.colour + (it.dash ? ';border-top-style:dashed' : '') }));
      sw.textContent = '';
      span.appendChild(document.createTextNode(it.name));
    });
  }
  // series: [{x:[], y:[], name, colour, dash, width}], hlines: [{y, name, colour}]
  function linePlot(parent, o) {
    var wrap = add(parent, h('div', { 'class': 'plotbox' }));
    var xs = [], ys = [];
    // A series marked noFit (a diverged flight) is drawn but sets no range.
    o.series.forEach(function (se) { if (!se.noFit) { xs = xs.concat(se.x); ys = ys.concat(se.y); } });
    if (!ys.length) o.series.forEach(function (se) { xs = xs.concat(se.x); ys = ys.concat(se.y); });
    (o.hlines || []).forEach(function (l) { ys.push(l.y); });
    var f = frame(wrap, { title: o.title, xlabel: o.xlabel, ylabel: o.ylabel, x: o.xrange || extent(xs), y: o.yrange || extent(ys, o.ylog),
                          ylog: o.ylog, width: o.width, height: o.height });
    (o.hlines || []).forEach(function (l) {
      if (o.ylog && !(l.y > 0)) return;
      s('line', { x1: f.L, x2: f.W - f.R, y1: f.sy(l.y), y2: f.sy(l.y), stroke: l.colour || '#000', 'stroke-dasharray': '5 3',
                  'stroke-width': 1.5 }, f.svg);
    });
    o.series.forEach(function (se) {
      var d = '';
      for (var i = 0; i < se.x.length; ++i) {
        var v = se.y[i];
        if (v === null || !isFinite(v) || (o.ylog && v <= 0)) { d += ' '; continue; }
        d += (d === '' || d[d.length - 1] === ' ' ? 'M' : 'L') + f.sx(se.x[i]).toFixed(1) + ',' + f.sy(v).toFixed(1);
      }
      s('path', { d: d.replace(/ +/g, ' ').trim(), fill: 'none', stroke: se.colour, 'stroke-width': se.width || 1.6,
                  'stroke-dasharray': se.dash ? '6 3' : null, 'class': 'series' }, f.g);
    });
    var items = o.series.filter(function (se) { return se.name; }).map(function (se) { return { name: se.name, colour: se.colour, dash: se.dash }; });
    (o.hlines || []).forEach(function (l) { if (l.name) items.push({ name: l.name, colour: l.colour || '#000', dash: true }); });
    if (items.length) legend(wrap, items);
    return f;
  }

  // --- tables --------------------------------------------------------------
  // columns: [{key, label, num}] ; rows: [{cells: {key: value}, onclick}]
  function table(parent, columns, rows, o) {
    o = o || {};
    var wrap = add(parent, h('div', { 'class': 'tablewrap' }));
    var t = add(wrap, h('table', { 'class': 'data' + (o.cls ? ' ' + o.cls : ''), id: o.id }));
    var head = add(add(t, h('thead')), h('tr'));
    var body = add(t, h('tbody'));
    var sortKey = null, sortDir = 1;
    function draw() {
      var list = rows.slice();
      if (sortKey !== null) {
        var col = columns.filter(function (c) { return c.key === sortKey; })[0];
        list.sort(function (a, b) {
          var u = a.cells[sortKey], v = b.cells[sortKey];
          if (col.num) {
            u = num(u); v = num(v);
            if (isNaN(u) && isNaN(v)) return 0;
            if (isNaN(u)) return 1;
            if (isNaN(v)) return -1;
            return (u - v) * sortDir;
          }
          return String(u === undefined ? '' : u).localeCompare(String(v === undefined ? '' : v)) * sortDir;
        });
      }
      while (body.firstChild) body.removeChild(body.firstChild);
      list.forEach(function (r) {
        var tr = add(body, h('tr', r.attrs));
        columns.forEach(function (c) {
          var v = r.cells[c.key];
          // false (a hard goal missed, a rotor band left) and diverged in red.
          add(tr, h('td', c.num ? { 'class': 'n', title: v === undefined ? null : String(v) } : (v === 'false' || v === 'diverged' ? { 'class': 'bad' } : null),
                    c.num && v !== '' && v !== undefined && !isNaN(num(v)) && !c.exact ? fmt(num(v)) : (v === undefined ? '' : v)));
        });
        if (r.onclick) { tr.className += ' clickable'; tr.addEventListener('click', r.onclick); }
      });
    }
    columns.forEach(function (c) {
      var th = add(head, h('th', { title: 'sort by ' + c.label }, c.label));
      th.addEventListener('click', function () {
        if (sortKey === c.key) sortDir = -sortDir; else { sortKey = c.key; sortDir = 1; }
        Array.prototype.forEach.call(head.children, function (x) { x.removeAttribute('data-sort'); });
        th.setAttribute('data-sort', sortDir > 0 ? 'asc' : 'desc');
        draw();
      });
    });
    draw();
    return t;
  }
  // A CSV held as {columns: [...], rows: [[...]]}: every column, sortable.
  function csvTable(parent, csv, o) {
    var cols = csv.columns.map(function (c, i) {
      var numeric = csv.rows.length > 0 && csv.rows.every(function (r) { return r[i] === '' || !isNaN(num(r[i])); }) &&
                    csv.rows.some(function (r) { return r[i] !== ''; });
      return { key: String(i), label: c, num: numeric };
    });
    var rows = csv.rows.map(function (r, k) {
      var cells = {};
      r.forEach(function (v, i) { cells[String(i)] = v; });
      return { cells: cells, onclick: o && o.onclick ? function () { o.onclick(k, r); } : null };
    });
    return table(parent, cols, rows, o);
  }
  function kv(parent, pairs, cls) {
    var t = add(parent, h('table', { 'class': 'kv' + (cls ? ' ' + cls : '') }));
    pairs.forEach(function (p) {
      var tr = add(t, h('tr'));
      add(tr, h('th', null, p[0]));
      add(tr, h('td', p[2] ? { 'class': p[2] } : null, p[1]));
    });
    return t;
  }

  // --- the header every page shares ----------------------------------------
  function header() {
    var m = D.meta;
    document.title = m.title;
    var top = document.getElementById('top');
    add(top, h('h1', null, m.title));
    var pairs = [['run folder', m.run_dir], ['command', m.command], ['report by', 'sera ' + m.version + ', written ' + m.written]];
    if (m.seed !== undefined && m.seed !== null) pairs.push(['seed', String(m.seed)]);
    if (m.rerun) pairs.push(['to re-run', m.rerun]);
    kv(top, pairs, 'meta');
    (m.notes || []).forEach(function (n) { para(top, n, 'note'); });
    if (m.config_yaml) {
      var det = add(top, h('details'));
      add(det, h('summary', null, 'the resolved configuration (config.yaml, ' + m.config_yaml.split('\n').length + ' lines)'));
      add(det, h('pre', { 'class': 'config' }, m.config_yaml));
    }
  }

  // --- a tune -------------------------------------------------------------
  function renderTune() {
    var T = D.tune;
    var col = {};
    T.columns.forEach(function (c, i) { col[c] = i; });
    var cell = function (row, name) { return col[name] === undefined ? '' : T.rows[row][col[name]]; };
    var roleOf = {};
    ['A', 'B', 'knee'].forEach(function (k) { if (T.points[k] !== undefined && T.points[k] !== null) roleOf[T.points[k]] = (roleOf[T.points[k]] ? roleOf[T.points[k]] + ', ' : '') + k; });
    var hard = T.goals.filter(function (g) { return g.hard; }).map(function (g) { return g.name; });
    var soft = T.objectives;
    var plotCols = soft.concat(hard.filter(function (n) { return col[n] !== undefined; }));

    var sec = section('Front', 'front');
    para(sec, T.rows.length + ' rows in pareto.csv, ' + T.meeting + ' meet every hard goal (' + hard.join(', ') +
         '). Filled: meets every hard goal; hollow: misses one; diverged rows are not drawn. Hover a point for its row, click it for its gains and responses.');
    var controls = add(sec, h('div', { 'class': 'controls' }));
    var selX = add(controls, h('select', { id: 'axis-x' }));
    var selY = add(controls, h('select', { id: 'axis-y' }));
    plotCols.forEach(function (c) { add(selX, h('option', { value: c }, c)); add(selY, h('option', { value: c }, c)); });
    selX.value = soft[0];
    selY.value = soft.length > 1 ? soft[1] : (plotCols[1] || soft[0]);
    controls.insertBefore(document.createTextNode('x: '), selX);
    controls.insertBefore(document.createTextNode(' y: '), selY);
    // The manual sets can lie far from the front; this zooms to the front alone.
    var fitLabel = add(controls, h('label', null));
    var fitFront = add(fitLabel, h('input', { type: 'checkbox', id: 'fit-front' }));
    fitLabel.appendChild(document.createTextNode(' axes fit the front only'));
    fitLabel.style.marginLeft = '16px';
    var plotDiv = add(sec, h('div', { id: 'front-plot', 'class': 'frontbox' }));
    var tip = add(document.body, h('div', { 'class': 'tip', id: 'tip' }));
    tip.style.display = 'none';
    var detail = add(sec, h('div', { id: 'detail' }));
    para(detail, 'Click a point (or a table row) to see its gains and responses.', 'note');
    var selected = null;

    function tipText(r) {
      var lines = ['row ' + r + (roleOf[r] ? ' (' + roleOf[r] + ')' : '')];
      soft.forEach(function (g) { lines.push(g + ' = ' + fmt(num(cell(r, g)))); });
      var miss = cell(r, 'hard_goals_missed');
      lines.push('hard goals: ' + (cell(r, 'status') === 'diverged' ? 'diverged' : miss === '' ? 'all met' : 'missed: ' + miss));
      lines.push('rotor forces ' + fmt(num(cell(r, 'min_demanded_rotor_force_n'))) + ' … ' + fmt(num(cell(r, 'max_demanded_rotor_force_n'))) +
                 ' N' + (cell(r, 'within_rotor_limits') === '' ? '' : ' (within the band: ' + cell(r, 'within_rotor_limits') + ')'));
      lines.push('lowest altitude ' + fmt(num(cell(r, 'min_altitude_m'))) + ' m');
      return lines.join('\n');
    }
    function drawFront() {
      while (plotDiv.firstChild) plotDiv.removeChild(plotDiv.firstChild);
      var xn = selX.value, yn = selY.value;
      var pts = [];
      T.rows.forEach(function (r, k) {
        var x = num(cell(k, xn)), y = num(cell(k, yn));
        if (cell(k, 'status') !== 'diverged' && isFinite(x) && isFinite(y)) pts.push({ k: k, x: x, y: y });
      });
      var mx = [], my = [];
      pts.forEach(function (p) { mx.push(p.x); my.push(p.y); });
      var marks = [];
      T.manual.forEach(function (m) {
        var x = m.goals ? m.goals[xn] : null, y = m.goals ? m.goals[yn] : null;
        if (m.flies && typeof x === 'number' && typeof y === 'number') {
          marks.push({ name: m.name, x: x, y: y });
          if (!fitFront.checked) { mx.push(x); my.push(y); }
        }
      });
      var xlog = wantsLog(mx), ylog = wantsLog(my);
      var xr = extent(mx, xlog), yr = extent(my, ylog);
      var outside = marks.filter(function (m) { return m.x < xr[0] || m.x > xr[1] || m.y < yr[0] || m.y > yr[1]; });
      marks = marks.filter(function (m) { return outside.indexOf(m) < 0; });
      var f = frame(plotDiv, { x: xr, y: yr, xlog: xlog, ylog: ylog, xlabel: xn, ylabel: yn,
                               width: 720, height: 440, title: 'front: ' + xn + ' against ' + yn });
      var layer = s('g', { 'class': 'points' }, f.svg);
      pts.forEach(function (p) {
        var ok = cell(p.k, 'hard_goals_missed') === '';
        var c = s('circle', { cx: f.sx(p.x).toFixed(2), cy: f.sy(p.y).toFixed(2), r: 5, 'class': 'pt ' + (ok ? 'ok' : 'miss') + (selected === p.k ? ' sel' : ''),
                              'data-row': p.k }, layer);
        c.addEventListener('mouseenter', function (ev) { tip.textContent = tipText(p.k); tip.style.display = 'block'; moveTip(ev); });
        c.addEventListener('mousemove', moveTip);
        c.addEventListener('mouseleave', function () { tip.style.display = 'none'; });
        c.addEventListener('click', function () { select(p.k); });
      });
      // A, B and the knee: marks over their rows, letting clicks through.
      var over = s('g', { 'class': 'marks' }, f.svg);
      var shapes = { A: '#c03020', B: '#2060c0', knee: '#000000' };
      ['A', 'B', 'knee'].forEach(function (name, i) {
        var r = T.points[name];
        if (r === undefined || r === null) return;
        var p = pts.filter(function (q) { return q.k === r; })[0];
        if (!p) return;
        var x = f.sx(p.x), y = f.sy(p.y), d = 10 + 2 * i;
        s(name === 'knee' ? 'rect' : 'polygon', name === 'knee' ?
          { x: x - 8, y: y - 8, width: 16, height: 16, fill: 'none', stroke: shapes[name], 'stroke-width': 2, 'class': 'mark', 'data-mark': name } :
          { points: (x) + ',' + (y - d) + ' ' + (x + d) + ',' + y + ' ' + x + ',' + (y + d) + ' ' + (x - d) + ',' + y, fill: 'none',
            stroke: shapes[name], 'stroke-width': 2, 'class': 'mark', 'data-mark': name }, over);
        var flip = x > f.W * 0.7;
        stext(over, flip ? x - 12 : x + 12, name === 'knee' ? y + 20 : y - 10, name === 'knee' ? 'knee' : name + ' (least ' + soft[i] + ')',
              { fill: shapes[name], 'class': 'marklabel', 'text-anchor': flip ? 'end' : 'start' });
      });
      marks.forEach(function (m) {
        var x = f.sx(m.x), y = f.sy(m.y);
        s('path', { d: 'M' + (x - 7) + ',' + (y - 7) + 'L' + (x + 7) + ',' + (y + 7) + 'M' + (x - 7) + ',' + (y + 7) + 'L' + (x + 7) + ',' + (y - 7),
                    stroke: '#806000', 'stroke-width': 2.2, 'class': 'mark manual' }, over);
        var right = x > f.W * 0.7;
        stext(over, right ? x - 9 : x + 9, y + 16, 'manual ' + m.name, { fill: '#806000', 'class': 'marklabel', 'text-anchor': right ? 'end' : 'start' });
      });
      legend(plotDiv, [{ name: 'meets every hard goal (filled)', colour: '#1f77b4' }, { name: 'misses a hard goal (hollow)', colour: '#1f77b4', dash: true },
                       { name: 'A, B: diamonds; knee: square', colour: '#000' }, { name: 'manual sets: crosses', colour: '#806000' }]);
      if (outside.length) para(plotDiv, 'outside these axes: ' + outside.map(function (m) { return 'manual ' + m.name; }).join(', '), 'note');
      var hidden = T.rows.length - pts.length;
      if (hidden > 0) para(plotDiv, hidden + ' row(s) not drawn: diverged, or no value for an axis.', 'note');
    }
    function moveTip(ev) { tip.style.left = (ev.pageX + 14) + 'px'; tip.style.top = (ev.pageY + 10) + 'px'; }
    selX.addEventListener('change', drawFront);
    selY.addEventListener('change', drawFront);
    fitFront.addEventListener('change', drawFront);

    function select(r) {
      selected = r;
      Array.prototype.forEach.call(document.querySelectorAll('#front-plot circle.pt'), function (c) {
        c.classList.toggle('sel', Number(c.getAttribute('data-row')) === r);
      });
      while (detail.firstChild) detail.removeChild(detail.firstChild);
      add(detail, h('h3', { id: 'detail-title' }, 'row ' + r + (roleOf[r] ? ' (' + roleOf[r] + ')' : '')));
      var grid = add(detail, h('div', { 'class': 'cols' }));
      var left = add(grid, h('div'));
      add(left, h('h4', null, 'gains'));
      var gt = add(left, h('table', { 'class': 'kv gains', id: 'gains' }));
      T.gain_columns.forEach(function (g) {
        var tr = add(gt, h('tr'));
        add(tr, h('th', null, g));
        add(tr, h('td', { 'class': 'n', 'data-gain': g }, cell(r, g)));
      });
      var right = add(grid, h('div'));
      add(right, h('h4', null, 'goals (normalised: 1 is the limit)'));
      var goalPairs = T.goals.map(function (g) {
        var v = num(cell(r, g.name));
        return [g.name + (g.hard ? ' (hard)' : ' (soft)'), fmt(v), g.hard && v > 1 ? 'bad' : ''];
      });
      kv(right, goalPairs);
      add(right, h('h4', null, 'feasibility'));
      kv(right, [['status', cell(r, 'status')],
                 ['hard goals', cell(r, 'hard_goals_missed') === '' ? 'all met' : 'missed: ' + cell(r, 'hard_goals_missed'), cell(r, 'hard_goals_missed') === '' ? '' : 'bad'],
                 ['demanded rotor forces', fmt(num(cell(r, 'min_demanded_rotor_force_n'))) + ' … ' + fmt(num(cell(r, 'max_demanded_rotor_force_n'))) + ' N' +
                  (T.rotor_band ? ' (band ' + fmt(T.rotor_band[0]) + ' … ' + fmt(T.rotor_band[1]) + ' N)' : '')],
                 ['within the rotor band', cell(r, 'within_rotor_limits'), cell(r, 'within_rotor_limits') === 'false' ? 'bad' : ''],
                 ['saturated', fmt(num(cell(r, 'saturation_time_s'))) + ' s'],
                 ['lowest altitude', fmt(num(cell(r, 'min_altitude_m'))) + ' m'],
                 ['max position deviation', fmt(num(cell(r, 'max_position_deviation_m'))) + ' m'],
                 ['max tilt', fmt(num(cell(r, 'max_tilt_deg'))) + ' deg']]);
      if (T.validation) validationFor(right, r);
      responses(detail, r);
    }
    function validationFor(parent, r) {
      var V = T.validation, rc = V.columns.indexOf('row');
      var mine = V.rows.filter(function (x) { return rc >= 0 && x[rc] === String(r); });
      add(parent, h('h4', null, 'validation (validation.csv)'));
      if (!mine.length) { para(parent, 'no validation rows for this row', 'note'); return; }
      csvTable(parent, { columns: V.columns, rows: mine });
    }
    function responses(parent, r) {
      var R = T.responses;
      add(parent, h('h4', null, 'responses (re-flown when the report was written; ' + R.rows[r].plant + ')'));
      var box = add(parent, h('div', { 'class': 'plots', id: 'responses' }));
      var row = R.rows[r], t = R.t.slice(0, row.e.length);
      var others = [];
      ['knee', 'A', 'B'].forEach(function (k) { var q = T.points[k]; if (q !== undefined && q !== null && q !== r && others.indexOf(q) < 0) others.push(q); });
      var grey = function (q, key, j) {
        var rr = R.rows[q];
        var v = j === undefined ? rr[key] : rr[key][j];
        return { x: R.t.slice(0, v.length), y: v, colour: '#bbbbbb', width: 1.2, name: null };
      };
      var ghost = others.map(function (q) { return q; });
      var ghostNote = ghost.length ? ' (grey: ' + ghost.map(function (q) { return roleOf[q] + ', row ' + q; }).join('; ') + ')' : '';
      linePlot(box, { title: 'position error |p_ref − p|' + ghostNote, xlabel: 't (s)', ylabel: 'm', ylog: true,
                      series: ghost.map(function (q) { return grey(q, 'e'); }).concat([{ x: t, y: row.e, colour: COLOURS[0], name: 'row ' + r + ' (largest in each ' + fmt(R.bucket_s) + ' s)' }]),
                      hlines: [{ y: R.tracking_threshold_m, name: fmt(R.tracking_threshold_m) + ' m (tracking threshold)', colour: '#444' }] });
      linePlot(box, { title: 'altitude z', xlabel: 't (s)', ylabel: 'z (m)',
                      series: ghost.map(function (q) { return grey(q, 'z'); }).concat([{ x: t, y: row.z, colour: COLOURS[0], name: 'row ' + r },
                               { x: R.t, y: R.ref.z, colour: '#000', dash: true, name: 'reference' }]) });
      row.j.forEach(function (jv, j) {
        linePlot(box, { title: 'joint ' + (j + 1), xlabel: 't (s)', ylabel: 'η' + (j + 1) + ' (deg)',
                        series: ghost.map(function (q) { return grey(q, 'j', j); }).concat([{ x: t, y: jv, colour: COLOURS[0], name: 'row ' + r },
                                 { x: R.t, y: R.ref.j[j], colour: '#000', dash: true, name: 'reference' }]) });
      });
      linePlot(box, { title: 'x-y path', xlabel: 'x (m)', ylabel: 'y (m)', width: 300,
                      series: ghost.map(function (q) { var g = grey(q, 'y'); g.x = R.rows[q].x; return g; }).concat([{ x: row.x, y: row.y, colour: COLOURS[0], name: 'row ' + r },
                               { x: R.ref.x, y: R.ref.y, colour: '#000', dash: true, name: 'reference' }]) });
      var band = T.rotor_band ? [{ y: T.rotor_band[0], name: 'rotor band ' + fmt(T.rotor_band[0]) + ' … ' + fmt(T.rotor_band[1]) + ' N', colour: '#d62728' },
                                 { y: T.rotor_band[1], colour: '#d62728' }] : [];
      linePlot(box, { title: 'demanded rotor forces (envelope of the 4 rotors)', xlabel: 't (s)', ylabel: 'N', hlines: band,
                      series: [{ x: t, y: row.fmax, colour: COLOURS[1], name: 'highest' }, { x: t, y: row.fmin, colour: COLOURS[2], name: 'lowest' }] });
    }

    // The table of every row.
    var tsec = section('Every row', 'rows');
    para(tsec, 'Click a column head to sort, a row to select it. The misses are pareto.csv\'s hard_goals_missed; the full row is in the gains panel and pareto.csv.');
    var cols = [{ key: 'row', label: 'row', num: true }, { key: 'role', label: 'point' }];
    soft.forEach(function (g) { cols.push({ key: g, label: g, num: true }); });
    hard.forEach(function (g) { if (col[g] !== undefined) cols.push({ key: g, label: g + ' (hard)', num: true }); });
    [['min_demanded_rotor_force_n', 'min rotor N'], ['max_demanded_rotor_force_n', 'max rotor N'], ['within_rotor_limits', 'in band'],
     ['min_altitude_m', 'lowest z m'], ['status', 'status'], ['hard_goals_missed', 'misses']].forEach(function (p) {
      if (col[p[0]] !== undefined) cols.push({ key: p[0], label: p[1], num: /_n$|_m$/.test(p[0]) });
    });
    var trows = T.rows.map(function (r, k) {
      var cells = { row: String(k), role: roleOf[k] || '' };
      cols.forEach(function (c) { if (c.key !== 'row' && c.key !== 'role') cells[c.key] = cell(k, c.key); });
      if (cells.hard_goals_missed === '' && cells.status !== 'diverged') cells.hard_goals_missed = 'none';
      return { cells: cells, attrs: { 'data-row': k }, onclick: function () { select(k); window.scrollTo(0, document.getElementById('front').offsetTop); } };
    });
    table(tsec, cols, trows, { id: 'rowtable' });

    var csec = section('How the responses were computed', 'cost');
    para(csec, T.responses.cost);
    if (T.manual.length) {
      var msec = section('Manual sets', 'manual');
      var mcols = [{ key: 'name', label: 'set' }];
      soft.forEach(function (g) { mcols.push({ key: g, label: g, num: true }); });
      mcols.push({ key: 'miss', label: 'misses' });
      table(msec, mcols, T.manual.map(function (m) {
        var c = { name: m.name, miss: m.flies ? (m.hard_goals_missed.length ? m.hard_goals_missed.join('; ') : 'none') : 'diverged' };
        soft.forEach(function (g) { c[g] = m.goals && typeof m.goals[g] === 'number' ? String(m.goals[g]) : ''; });
        return { cells: c };
      }));
    }
    if (T.analysis) renderAnalysisInto(section('Margins (analysis.json)', 'analysis'), T.analysis);
    if (D.images && (D.images['pareto.png'] || D.images['responses.png'])) {
      var isec = section('The run\'s own plots', 'pngs');
      var det = add(isec, h('details'));
      add(det, h('summary', null, 'pareto.png and responses.png as sera tune drew them'));
      image(det, 'pareto.png', 'pareto.png');
      image(det, 'responses.png', 'responses.png');
    }
    drawFront();
    // The knee is what a colleague asks about first: shown from the start.
    if (T.points.knee !== undefined && T.points.knee !== null) select(T.points.knee);
  }

  // --- a compare ------------------------------------------------------------
  function renderCompare() {
    var C = D.compare;
    var mc = C.table.columns.indexOf('method'), sc = C.table.columns.indexOf('status');
    var status = {};
    C.table.rows.forEach(function (r) { status[r[mc]] = sc >= 0 ? r[sc] : ''; });
    var sec = section('Verdict', 'verdict');
    if (C.verdict) para(sec, typeof C.verdict === 'string' ? C.verdict : JSON.stringify(C.verdict));
    else {
      para(sec, 'compare.json states no verdict of its own. On the same scenario (' + C.methods.length + ' methods, a budget of ' +
           fmt(C.budget) + ' simulations per tuner), the least of each measure among the methods that completed:');
      var ul = add(sec, h('ul', { id: 'bests' }));
      C.table.columns.forEach(function (c, i) {
        if (i === mc || i === sc || /spent|mpc_/.test(c)) return;
        var best = null;
        C.table.rows.forEach(function (r) {
          var v = num(r[i]);
          if (status[r[mc]] === 'completed' && isFinite(v) && (best === null || v < best.v)) best = { v: v, m: r[mc] };
        });
        if (best) add(ul, h('li', null, c + ': ' + best.m + ' (' + fmt(best.v) + ')'));
      });
      var failed = Object.keys(status).filter(function (m) { return status[m] !== 'completed'; });
      if (failed.length) para(sec, 'Not completed (left out of the ranges of the plots, drawn dashed): ' + failed.map(function (m) { return m + ' (' + status[m] + ')'; }).join(', ') + '.');
    }
    var tsec = section('Methods', 'methods');
    csvTable(tsec, C.table, { id: 'methodtable' });
    if (C.note) para(tsec, C.note, 'note');
    var psec = section('Trajectories', 'trajectories');
    var box = add(psec, h('div', { 'class': 'plots' }));
    if (!C.traj.length) para(psec, 'no compare_plot.dat in the folder: no trajectories to draw', 'note');
    if (C.traj.length) {
      var bad = function (m) { return status[m.name] !== undefined && status[m.name] !== 'completed'; };
      var series = C.traj.map(function (m, i) { return { x: m.x, y: m.y, colour: COLOURS[i % COLOURS.length], name: m.name + (bad(m) ? ' (' + status[m.name] + ')' : ''), dash: bad(m), noFit: bad(m) }; });
      series.push({ x: C.traj[0].rx, y: C.traj[0].ry, colour: '#000', dash: true, name: 'reference' });
      linePlot(box, { title: 'x-y path', xlabel: 'x (m)', ylabel: 'y (m)', series: series, width: 460, height: 420 });
      for (var j = 0; j < C.traj[0].links.length; ++j) {
        linePlot(box, { title: 'link ' + (j + 1), xlabel: 't (s)', ylabel: 'η' + (j + 1) + ' (deg)',
                        series: C.traj.map(function (m, i) { return { x: m.t, y: m.links[j], colour: COLOURS[i % COLOURS.length], name: m.name + (bad(m) ? ' (' + status[m.name] + ')' : ''), dash: bad(m), noFit: bad(m) }; }) });
      }
    }
    if (D.images) {
      var isec = section('The run\'s own plots', 'pngs');
      var det = add(isec, h('details'));
      add(det, h('summary', null, 'links.png, trajectory.png and bars.png as sera compare drew them'));
      ['links.png', 'trajectory.png', 'bars.png'].forEach(function (n) { image(det, n); });
    }
  }

  // --- a study -----------------------------------------------------------
  function markdown(parent, text) {
    var lines = text.split('\n'), i = 0;
    function inline(el, t) { el.textContent = t.replace(/\*\*/g, '').replace(/`/g, ''); return el; }
    while (i < lines.length) {
      var l = lines[i];
      if (/^#{1,6} /.test(l)) { var n = l.match(/^#+/)[0].length; add(parent, inline(h('h' + Math.min(6, n + 2)), l.replace(/^#+ /, ''))); ++i; continue; }
      if (/^\s*\|/.test(l)) {
        var rows = [];
        while (i < lines.length && /^\s*\|/.test(lines[i])) { rows.push(lines[i]); ++i; }
        var cells = rows.map(function (r) { return r.trim().replace(/^\|/, '').replace(/\|$/, '').split('|').map(function (c) { return c.trim(); }); });
        var tb = add(add(parent, h('div', { 'class': 'tablewrap' })), h('table', { 'class': 'data md' }));
        cells.forEach(function (c, k) {
          if (k === 1 && c.every(function (x) { return /^:?-+:?$/.test(x); })) return;
          var tr = add(tb, h('tr'));
          c.forEach(function (x) { add(tr, inline(h(k === 0 ? 'th' : 'td'), x)); });
        });
        continue;
      }
      if (/^\s*[-*] /.test(l)) {
        var ul = add(parent, h('ul'));
        while (i < lines.length && /^\s*[-*] /.test(lines[i])) { add(ul, inline(h('li'), lines[i].replace(/^\s*[-*] /, ''))); ++i; }
        continue;
      }
      if (l.trim() === '') { ++i; continue; }
      // ![alt](file.png): the picture, inline, when the folder had it.
      var im = l.trim().match(/^!\[([^\]]*)\]\(([^)]+)\)$/);
      if (im) {
        if (D.images && D.images[im[2]]) image(parent, im[2], im[1]);
        else para(parent, '(' + im[2] + ': not in the folder)', 'note');
        ++i;
        continue;
      }
      var buf = [];
      while (i < lines.length && lines[i].trim() !== '' && !/^(#|\s*\||\s*[-*] )/.test(lines[i])) { buf.push(lines[i]); ++i; }
      add(parent, inline(h('p'), buf.join(' ')));
    }
  }
  function quantile(sorted, p) {
    if (!sorted.length) return NaN;
    var x = (sorted.length - 1) * p, lo = Math.floor(x), hi = Math.ceil(x);
    return sorted[lo] + (sorted[hi] - sorted[lo]) * (x - lo);
  }
  function boxPlot(parent, title, groups, ylabel) {
    // groups: [{label, values}]
    var all = [];
    groups.forEach(function (g) { all = all.concat(g.values); });
    var W = Math.max(300, 70 * groups.length + 80);
    var f = frame(add(parent, h('div', { 'class': 'plotbox' })), { title: title, x: [0, groups.length], y: extent(all), width: W, height: 260, ylabel: ylabel, noXTicks: true });
    groups.forEach(function (g, i) {
      var v = g.values.filter(isFinite).sort(function (a, b) { return a - b; });
      var cx = f.sx(i + 0.5), w = Math.min(40, (f.sx(1) - f.sx(0)) * 0.6);
      stext(f.svg, cx, f.H - f.B + 16, g.label, { 'text-anchor': 'middle' });
      if (!v.length) return;
      var q1 = quantile(v, 0.25), q2 = quantile(v, 0.5), q3 = quantile(v, 0.75);
      var colour = COLOURS[g.colour % COLOURS.length];
      s('line', { x1: cx, x2: cx, y1: f.sy(v[0]), y2: f.sy(v[v.length - 1]), stroke: colour }, f.svg);
      s('rect', { x: cx - w / 2, y: f.sy(q3), width: w, height: Math.max(1, f.sy(q1) - f.sy(q3)), fill: colour, 'fill-opacity': 0.25, stroke: colour, 'class': 'box' }, f.svg);
      s('line', { x1: cx - w / 2, x2: cx + w / 2, y1: f.sy(q2), y2: f.sy(q2), stroke: colour, 'stroke-width': 2.5 }, f.svg);
      v.forEach(function (x) { s('circle', { cx: cx + w * 0.6, cy: f.sy(x), r: 2.5, fill: colour }, f.svg); });
    });
  }
  function renderStudy() {
    var S = D.study;
    var sec = section('Report (report.md)', 'report');
    markdown(sec, S.report_md || 'no report.md in the folder');
    var csvCol = function (name) { return S.cases.columns.indexOf(name); };
    var gi = csvCol('group'), mi = csvCol('method'), hi = csvCol('hypervolume'), ii = csvCol('case');
    // One colour per method on every plot of the page; groups in study.csv's order.
    var methodOrder = [], groupOrder = [];
    S.cases.rows.forEach(function (r) {
      if (mi >= 0 && methodOrder.indexOf(r[mi]) < 0) methodOrder.push(r[mi]);
      if (gi >= 0 && groupOrder.indexOf(r[gi]) < 0) groupOrder.push(r[gi]);
    });
    var methodColour = function (m) { var k = methodOrder.indexOf(m); return COLOURS[(k < 0 ? methodOrder.length : k) % COLOURS.length]; };
    var bsec = section('Hypervolume per group and method (study.csv)', 'boxes');
    var pretty = function (g) { return String(g).split('__').join(', '); };
    if (hi >= 0 && mi >= 0) {
      var byGroup = {}, methods = methodOrder;
      S.cases.rows.forEach(function (r) {
        var g = gi >= 0 ? r[gi] : 'all';
        if (S.reference_methods.indexOf(r[mi]) >= 0) return;
        var G = (byGroup[g] = byGroup[g] || {});
        (G[r[mi]] = G[r[mi]] || []).push(num(r[hi]));
      });
      para(bsec, 'One panel per group, one box per tuner over its seeds (median, quartiles, range; the dots are the runs), on the study\'s one hypervolume reference. An empty case (no point meets every hard goal) counts 0.' +
           (S.reference_methods.length ? ' ' + S.reference_methods.join(', ') + ': a reference row, not a front; not drawn.' : ''));
      var bbox = add(bsec, h('div', { 'class': 'plots' }));
      Object.keys(byGroup).forEach(function (g) {
        boxPlot(bbox, pretty(g), methods.filter(function (m) { return byGroup[g][m]; }).map(function (m) {
          return { label: m, values: byGroup[g][m], colour: methods.indexOf(m) };
        }), 'hypervolume');
      });
    } else para(bsec, 'study.csv has no hypervolume or method column', 'note');
    var asec = section('Median attainment fronts (attainment/)', 'attainment');
    var groups = {};
    S.attainment.forEach(function (a) { (groups[a.group] = groups[a.group] || []).push(a); });
    var abox = add(asec, h('div', { 'class': 'plots' }));
    var order = groupOrder.filter(function (g) { return groups[g]; }).concat(Object.keys(groups).filter(function (g) { return groupOrder.indexOf(g) < 0; }));
    var emptyGroups = [];
    order.forEach(function (g) {
      if (groups[g].every(function (a) { return !a.points.length; })) { emptyGroups.push(pretty(g)); return; }
      var series = groups[g].filter(function (a) { return a.points.length; }).map(function (a) {
        return { x: a.points.map(function (p) { return p[0]; }), y: a.points.map(function (p) { return p[1]; }), colour: methodColour(a.method), name: a.method };
      });
      var xs = [], ys = [];
      series.forEach(function (se) { xs = xs.concat(se.x); ys = ys.concat(se.y); });
      var xlog = wantsLog(xs), ylog = wantsLog(ys);
      var box = add(abox, h('div', { 'class': 'plotbox' }));
      var f = frame(box, { title: pretty(g), x: extent(xs, xlog), y: extent(ys, ylog), xlog: xlog, ylog: ylog, xlabel: S.objectives[0] || 'objective 1', ylabel: S.objectives[1] || 'objective 2' });
      series.forEach(function (se) {
        var order = se.x.map(function (_, k) { return k; }).sort(function (a, b) { return se.x[a] - se.x[b]; });
        var d = '';
        order.forEach(function (k, n) {
          var X = f.sx(se.x[k]), Y = f.sy(se.y[k]);
          if (n === 0) d = 'M' + X.toFixed(1) + ',' + Y.toFixed(1);
          else d += 'H' + X.toFixed(1) + 'V' + Y.toFixed(1);
          s('circle', { cx: X, cy: Y, r: 3, fill: se.colour }, f.g);
        });
        s('path', { d: d, fill: 'none', stroke: se.colour, 'stroke-width': 1.6 }, f.g);
      });
      legend(box, series.map(function (se) { return { name: se.name, colour: se.colour }; }));
    });
    if (!S.attainment.length) para(asec, 'no attainment files', 'note');
    if (emptyGroups.length) para(asec, 'No attainment front (no run kept a point meeting every hard goal): ' + emptyGroups.join('; ') + '.', 'note');
    var csec = section('Cases (study.csv): click a case for its front and gains', 'cases');
    var detail = h('div', { id: 'case-detail' });
    csvTable(csec, S.cases, { id: 'casetable', onclick: function (k, r) { showCase(detail, ii >= 0 ? r[ii] : String(k)); } });
    csec.appendChild(detail);
  }
  function showCase(parent, id) {
    while (parent.firstChild) parent.removeChild(parent.firstChild);
    var c = D.study.case_fronts[id];
    add(parent, h('h3', null, 'case ' + id));
    if (!c) { para(parent, 'no front.csv for this case (a failed or unfinished case)', 'note'); return; }
    var obj = D.study.objectives;
    var xi = c.columns.indexOf(obj[0]), yi = c.columns.indexOf(obj[1]);
    // The table: row, the objectives, then the gains.
    var first = [xi, yi].filter(function (i) { return i >= 0; });
    var order = first.concat(c.columns.map(function (_, i) { return i; }).filter(function (i) { return first.indexOf(i) < 0; }));
    var view = { columns: ['row'].concat(order.map(function (i) { return c.columns[i]; })),
                 rows: c.rows.map(function (r, k) { return [String(k)].concat(order.map(function (i) { return r[i]; })); }) };
    var grid = add(parent, h('div', { 'class': 'cols' }));
    var left = add(grid, h('div'));
    var gainsBox = add(grid, h('div', { id: 'case-gains' }));
    var pick = function (k) {
      Array.prototype.forEach.call(left.querySelectorAll('circle.pt'), function (p) { p.classList.toggle('sel', Number(p.getAttribute('data-row')) === k); });
      showGains(gainsBox, c, k, id);
    };
    if (xi >= 0 && yi >= 0 && c.rows.length) {
      var xs = c.rows.map(function (r) { return num(r[xi]); }), ys = c.rows.map(function (r) { return num(r[yi]); });
      var xlog = wantsLog(xs), ylog = wantsLog(ys);
      var f = frame(add(left, h('div', { 'class': 'plotbox' })), { title: 'front of the case', x: extent(xs, xlog), y: extent(ys, ylog), xlog: xlog, ylog: ylog, xlabel: obj[0], ylabel: obj[1] });
      c.rows.forEach(function (r, k) {
        if (!isFinite(xs[k]) || !isFinite(ys[k])) return;
        var p = s('circle', { cx: f.sx(xs[k]), cy: f.sy(ys[k]), r: 5, 'class': 'pt ok', 'data-row': k }, f.svg);
        p.addEventListener('click', function () { pick(k); });
      });
    }
    para(left, c.rows.length + ' front row(s); click a point or a row for its gains.', 'note');
    csvTable(parent, view, { onclick: function (k) { pick(k); } });
    if (c.rows.length) pick(0);
  }
  function showGains(parent, c, k, id) {
    while (parent.firstChild) parent.removeChild(parent.firstChild);
    add(parent, h('h4', null, 'row ' + k));
    kv(parent, c.columns.map(function (name, i) { return [name, c.rows[k][i]]; }), 'gains');
    para(parent, 'fly it: sera simulate --run ' + D.meta.run_dir + '/cases/' + id + ' --row ' + k, 'note');
  }

  // --- analysis and validation (generic) -----------------------------------
  function scalarText(v) {
    if (v === null) return 'none';
    if (typeof v === 'number') return fmt(v);
    if (typeof v === 'object') return JSON.stringify(v);
    return String(v);
  }
  function loopTable(parent, loops, id) {
    var keys = ['name', 'gain_margin_db', 'phase_margin_deg', 'delay_margin_s', 'disk_margin', 'crossover_rad_s'];
    loops.forEach(function (l) { Object.keys(l).forEach(function (k) { if (keys.indexOf(k) < 0) keys.push(k); }); });
    table(parent, keys.map(function (k) { return { key: k, label: k, num: k !== 'name' }; }), loops.map(function (l) {
      var c = {};
      keys.forEach(function (k) { c[k] = l[k] === undefined ? '' : l[k] === null ? 'none' : (typeof l[k] === 'object' ? JSON.stringify(l[k]) : String(l[k])); });
      return { cells: c };
    }), { id: id });
  }
  // analysis.json as sera analyze writes it: the stability verdict, the
  // loops' margins, then whatever else it holds (modes, points, notes), each
  // drawn by its shape: scalars as a list, objects as key-value tables,
  // lists of objects as tables.
  function renderAnalysisInto(parent, A) {
    var pairs = [];
    if ('closed_loop_stable' in A) pairs.push(['closed loop stable', String(A.closed_loop_stable), A.closed_loop_stable === false ? 'bad' : '']);
    // Six digits: a radius of 0.99991 is stable and must not read as 1.
    if ('spectral_radius' in A) pairs.push(['spectral radius', typeof A.spectral_radius === 'number' ? String(Number(A.spectral_radius.toPrecision(6))) : scalarText(A.spectral_radius),
                                            A.spectral_radius >= 1 ? 'bad' : '']);
    var skip = ['closed_loop_stable', 'spectral_radius', 'loops', 'modes', 'command'];
    Object.keys(A).forEach(function (k) {
      if (skip.indexOf(k) < 0 && (typeof A[k] !== 'object' || A[k] === null)) pairs.push([k, scalarText(A[k])]);
    });
    kv(parent, pairs);
    if (A.closed_loop_stable === false) para(parent, 'The closed loop is unstable: the margins below do not apply.', 'note');
    if (Array.isArray(A.loops)) {
      add(parent, h('h3', null, 'loops'));
      loopTable(parent, A.loops, 'looptable');
      para(parent, 'none: the margin does not exist for this loop (no crossover of that kind: an unbounded margin).', 'note');
    }
    if (A.modes !== undefined) {
      add(parent, h('h3', null, 'modes'));
      if (Array.isArray(A.modes) && A.modes.length && typeof A.modes[0] === 'object' && !Array.isArray(A.modes[0])) {
        var mk = [];
        A.modes.forEach(function (m) { Object.keys(m).forEach(function (k) { if (mk.indexOf(k) < 0) mk.push(k); }); });
        table(parent, mk.map(function (k) { return { key: k, label: k, num: true }; }), A.modes.map(function (m) {
          var c = {};
          mk.forEach(function (k) { c[k] = m[k] === null || m[k] === undefined ? '' : (typeof m[k] === 'object' ? JSON.stringify(m[k]) : String(m[k])); });
          return { cells: c };
        }));
      } else add(parent, h('pre', null, JSON.stringify(A.modes, null, 1)));
    }
    Object.keys(A).forEach(function (k) {
      var v = A[k];
      if (skip.indexOf(k) >= 0 || v === null || typeof v !== 'object') return;
      add(parent, h('h3', null, k.replace(/_/g, ' ')));
      if (!Array.isArray(v)) { kv(parent, Object.keys(v).map(function (q) { return [q, scalarText(v[q])]; })); return; }
      if (!v.length || typeof v[0] !== 'object' || v[0] === null || Array.isArray(v[0])) { add(parent, h('pre', null, JSON.stringify(v))); return; }
      // A list of objects (e.g. the operating points): their scalars as a
      // table, a nested list of loops folded under each.
      // Nested objects (a point's modes) flattened one level: mode.damping.
      var flat = v.map(function (o) {
        var f = {};
        Object.keys(o).forEach(function (q) {
          if (Array.isArray(o[q])) return;
          if (o[q] !== null && typeof o[q] === 'object') Object.keys(o[q]).forEach(function (r) { f[q + '.' + r] = o[q][r]; });
          else f[q] = o[q];
        });
        return f;
      });
      var cols = ['name', 't_s'].filter(function (q) { return flat.some(function (f) { return q in f; }); });
      flat.forEach(function (f) { Object.keys(f).forEach(function (q) { if (cols.indexOf(q) < 0) cols.push(q); }); });
      table(parent, cols.map(function (q) { return { key: q, label: q, num: flat.every(function (f) { return f[q] === undefined || f[q] === null || typeof f[q] === 'number'; }) }; }),
            flat.map(function (f) { var c = {}; cols.forEach(function (q) { c[q] = f[q] === undefined ? '' : scalarText(f[q]); }); return { cells: c }; }));
      v.forEach(function (o, i) {
        if (!Array.isArray(o.loops)) return;
        var det = add(parent, h('details'));
        add(det, h('summary', null, 'loops at ' + (o.name !== undefined ? o.name : k + ' ' + i)));
        loopTable(det, o.loops);
      });
    });
    image(parent, 'analysis.png', 'analysis.png');
  }
  function renderAnalysis() { renderAnalysisInto(section('Stability and margins (analysis.json)', 'analysis'), D.analysis); }
  function renderValidation() {
    var V = D.validation;
    var sec = section('Validation (validation.csv)', 'validation');
    var hc = V.columns.indexOf('meets_hard_goals'), rc = V.columns.indexOf('within_rotor_limits');
    var meet = V.rows.filter(function (r) { return r[hc] === 'true'; }).length, band = V.rows.filter(function (r) { return r[rc] === 'true'; }).length;
    para(sec, V.rows.length + ' flights: ' + meet + ' meet every hard goal, ' + band + ' stay within the rotor limits.');
    var per = {}, order = [], ri = V.columns.indexOf('row');
    V.rows.forEach(function (r) {
      if (!per[r[ri]]) { per[r[ri]] = { n: 0, meet: 0, band: 0 }; order.push(r[ri]); }
      per[r[ri]].n++; if (r[hc] === 'true') per[r[ri]].meet++; if (r[rc] === 'true') per[r[ri]].band++;
    });
    var ul = add(sec, h('ul', { id: 'validation-rows' }));
    order.forEach(function (k) {
      var p = per[k];
      add(ul, h('li', p.meet < p.n || p.band < p.n ? { 'class': 'bad' } : null,
                'row ' + k + ': ' + p.meet + ' of ' + p.n + ' scenario(s) meet every hard goal, ' + p.band + ' of ' + p.n + ' stay within the rotor limits'));
    });
    csvTable(sec, V, { id: 'validationtable' });
    image(sec, 'validation.png');
  }

  header();
  ({ tune: renderTune, compare: renderCompare, study: renderStudy, analysis: renderAnalysis, validation: renderValidation })[D.kind]();
  // When the script started, parsed its data and finished drawing (ms after
  // navigation start), for the load-time measurement of the browser test.
  window.seraTiming = { started: started, parsed: parsed, drawn: performance.now() };
  document.body.setAttribute('data-ready', 'true');
})();
