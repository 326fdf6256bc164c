#include "robocoop/experiments/replay_html.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <variant>

namespace robocoop::experiments {

namespace {

// The player: plain JavaScript on a canvas, no library. Data in `RUN` (see replay_html()).
const char* const kPlayer = R"js(
const R = RUN, cv = document.getElementById('map'), cx = cv.getContext('2d');
const slider = document.getElementById('time'), label = document.getElementById('clock');
const play = document.getElementById('play'), speed = document.getElementById('speed');
const log = document.getElementById('log');
const colours = ['#1f77b4','#d95f02','#1b9e77','#7570b3','#e7298a','#66a61e','#e6ab02','#a6761d'];
const times = R.times, T = times.length ? times[times.length - 1] : 0;
let t = 0, playing = false, last = null;
slider.max = T; slider.step = Math.max(T / 2000, 0.01);
const b = R.bounds, pad = 0.5;
function fit() {
  const w = cv.clientWidth, h = cv.clientHeight;
  cv.width = w * devicePixelRatio; cv.height = h * devicePixelRatio;
  const sx = w / (b[2] - b[0] + 2 * pad), sy = h / (b[3] - b[1] + 2 * pad);
  return Math.min(sx, sy) * devicePixelRatio;
}
let S = fit();
window.addEventListener('resize', () => { S = fit(); draw(); });
const X = x => (x - b[0] + pad) * S, Y = y => cv.height - (y - b[1] + pad) * S;
function frame(tt) { // index of the last sample at or before tt
  let lo = 0, hi = times.length - 1;
  while (lo < hi) { const m = (lo + hi + 1) >> 1; if (times[m] <= tt) lo = m; else hi = m - 1; }
  return lo;
}
function draw() {
  const k = frame(t);
  cx.clearRect(0, 0, cv.width, cv.height);
  cx.strokeStyle = '#999'; cx.lineWidth = 1;
  cx.strokeRect(X(b[0]), Y(b[3]), (b[2] - b[0]) * S, (b[3] - b[1]) * S);
  cx.fillStyle = '#bbb';
  for (const o of R.obstacles) {
    cx.beginPath();
    if (o.circle) cx.arc(X(o.circle[0]), Y(o.circle[1]), o.circle[2] * S, 0, 2 * Math.PI);
    else { o.polygon.forEach((p, i) => i ? cx.lineTo(X(p[0]), Y(p[1])) : cx.moveTo(X(p[0]), Y(p[1]))); cx.closePath(); }
    cx.fill();
  }
  for (const l of R.landmarks) {
    cx.fillStyle = '#f2c200'; cx.beginPath();
    cx.moveTo(X(l.x), Y(l.y) - 8); cx.lineTo(X(l.x) - 7, Y(l.y) + 5); cx.lineTo(X(l.x) + 7, Y(l.y) + 5); cx.fill();
    cx.fillStyle = '#333'; cx.fillText(l.id, X(l.x) + 9, Y(l.y));
  }
  const show = id => document.getElementById(id).checked;
  R.agents.forEach((a, i) => {
    const c = colours[i % colours.length], s = a.samples;
    const at = s[Math.min(k, s.length - 1)];
    if (!at) return;
    if (show('trails')) { // the last 20 s
      cx.strokeStyle = c; cx.globalAlpha = 0.5; cx.beginPath();
      for (let j = Math.max(0, frame(t - 20)); j <= k && j < s.length; ++j) j ? cx.lineTo(X(s[j][0]), Y(s[j][1])) : cx.moveTo(X(s[j][0]), Y(s[j][1]));
      cx.stroke(); cx.globalAlpha = 1;
    }
    if (show('plans')) { // where its references go over the next 2 s
      cx.strokeStyle = c; cx.setLineDash([4, 3]); cx.beginPath(); let open = false;
      for (let j = k; j < s.length && times[j] <= t + 2; ++j) if (s[j][3] !== null) { open ? cx.lineTo(X(s[j][3]), Y(s[j][4])) : cx.moveTo(X(s[j][3]), Y(s[j][4])); open = true; }
      cx.stroke(); cx.setLineDash([]);
    }
    if (show('ranges')) {
      cx.strokeStyle = c; cx.globalAlpha = 0.25;
      for (const r of [a.sensing, a.radio]) { cx.beginPath(); cx.arc(X(at[0]), Y(at[1]), r * S, 0, 2 * Math.PI); cx.stroke(); }
      cx.globalAlpha = 1;
    }
    cx.fillStyle = c; cx.globalAlpha = 0.35; cx.beginPath(); cx.arc(X(at[0]), Y(at[1]), a.radius * S, 0, 2 * Math.PI); cx.fill();
    cx.globalAlpha = 1; cx.strokeStyle = c; cx.lineWidth = 2; cx.stroke();
    cx.beginPath(); cx.moveTo(X(at[0]), Y(at[1]));
    cx.lineTo(X(at[0] + 1.6 * a.radius * Math.cos(at[2])), Y(at[1] + 1.6 * a.radius * Math.sin(at[2]))); cx.stroke(); cx.lineWidth = 1;
    if (a.goal) { cx.strokeStyle = c; const g = a.goal; cx.beginPath(); cx.moveTo(X(g[0]) - 5, Y(g[1]) - 5); cx.lineTo(X(g[0]) + 5, Y(g[1]) + 5); cx.moveTo(X(g[0]) + 5, Y(g[1]) - 5); cx.lineTo(X(g[0]) - 5, Y(g[1]) + 5); cx.stroke(); }
    cx.fillStyle = '#222'; cx.fillText(a.id, X(at[0]) + a.radius * S + 3, Y(at[1]) - 3);
  });
  label.textContent = t.toFixed(1) + ' / ' + T.toFixed(1) + ' s';
  slider.value = t;
  const shown = R.log.filter(e => e[0] <= t);
  if (log.childElementCount !== shown.length) {
    log.textContent = '';
    for (const e of shown.slice(-200)) { const li = document.createElement('li'); li.textContent = e[0].toFixed(1) + ' s  ' + e[1]; log.appendChild(li); }
    log.scrollTop = log.scrollHeight;
  }
}
function tick(now) {
  if (playing) {
    if (last !== null) t = Math.min(T, t + (now - last) / 1000 * Number(speed.value));
    last = now; if (t >= T) playing = false;
    play.textContent = playing ? 'pause' : 'play';
    draw();
  }
  requestAnimationFrame(tick);
}
play.onclick = () => { if (t >= T) t = 0; playing = !playing; last = null; play.textContent = playing ? 'pause' : 'play'; };
slider.oninput = () => { t = Number(slider.value); draw(); };
for (const id of ['trails', 'plans', 'ranges']) document.getElementById(id).onchange = draw;
if (location.hash === '#play') { speed.value = '10'; playing = true; }
draw(); requestAnimationFrame(tick);
)js";

double rounded(double x) {
  return std::round(x * 1000.0) / 1000.0;
}

}  // namespace

std::string replay_html(const std::string& title, const Scenario& sc,
                        std::span<const PoseRow> poses, std::span<const EventRow> events,
                        std::span<const DecisionRow> decisions) {
  using nlohmann::json;
  json run;
  const auto& bb = sc.world.bounds;
  run["bounds"] = {bb.min.x(), bb.min.y(), bb.max.x(), bb.max.y()};
  run["obstacles"] = json::array();
  for (const auto& o : sc.world.obstacles) {
    if (const auto* c = std::get_if<behaviours::Circle>(&o.shape)) {
      run["obstacles"].push_back({{"circle", {c->center.x(), c->center.y(), c->radius}}});
    } else {
      json poly = json::array();
      for (const auto& v : std::get<behaviours::Polygon>(o.shape).vertices)
        poly.push_back({v.x(), v.y()});
      run["obstacles"].push_back({{"polygon", poly}});
    }
  }
  run["landmarks"] = json::array();
  for (const auto& l : sc.world.landmarks)
    run["landmarks"].push_back({{"id", l.id}, {"x", l.position.x()}, {"y", l.position.y()}});
  // Samples by time: every agent has one per record time (the recorder writes them together).
  std::vector<double> times;
  std::vector<json> samples(sc.agents.size(), json::array());
  for (const PoseRow& p : poses) {
    if (p.agent >= sc.agents.size()) continue;
    if (times.empty() || p.t > times.back() + 1e-9) times.push_back(rounded(p.t));
    samples[p.agent].push_back({rounded(p.x), rounded(p.y), rounded(p.theta),
                                p.x_ref ? json(rounded(*p.x_ref)) : json(nullptr),
                                p.y_ref ? json(rounded(*p.y_ref)) : json(nullptr)});
  }
  run["times"] = times;
  run["agents"] = json::array();
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const AgentSpec& a = sc.agents[i];
    const FamilySpec& f = sc.families[a.family];
    json agent{{"id", a.id},
               {"radius", f.robot.radius},
               {"sensing", f.sensors.range.max_range},
               {"radio", sc.radio.range},
               {"samples", samples[i]}};
    if (a.goal) agent["goal"] = {a.goal->x(), a.goal->y()};
    run["agents"].push_back(agent);
  }
  // Decisions and events, one list in time order.
  std::vector<std::pair<double, std::string>> entries;
  for (const DecisionRow& d : decisions) {
    // Update interactions run on every robot at every tick: listing them would hide the rest.
    if (d.agent >= sc.agents.size() || d.policy == "UPDATE") continue;
    entries.emplace_back(d.t, sc.agents[d.agent].id + " " + d.interaction +
                                  (d.targets.empty() ? "" : " -> " + d.targets));
  }
  for (const EventRow& e : events) {
    if (e.agent >= sc.agents.size()) continue;
    entries.emplace_back(e.t, sc.agents[e.agent].id + " [" + e.kind + "] " + e.detail);
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  run["log"] = json::array();
  for (const auto& [t, text] : entries) run["log"].push_back({rounded(t), text});
  // </script> cannot occur in JSON strings once '/' after '<' is escaped.
  std::string data = run.dump();
  for (std::size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 2))
    data.replace(at, 2, "<\\/");
  std::string safe_title;
  for (char c : title) safe_title += c == '<' ? "&lt;" : c == '&' ? "&amp;" : std::string(1, c);
  return "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + safe_title +
         "</title>\n<style>body{font-family:sans-serif;margin:0;display:flex;height:100vh}"
         "#main{flex:1;display:flex;flex-direction:column}#map{flex:1;width:100%}"
         "#bar{padding:6px;display:flex;gap:8px;align-items:center}#time{flex:1}"
         "#side{width:280px;border-left:1px solid #ccc;display:flex;flex-direction:column}"
         "#log{flex:1;overflow-y:auto;font-size:12px;margin:0;padding:4px "
         "8px;list-style:none}</style></head>\n"
         "<body><div id=\"main\"><div id=\"bar\"><b>" +
         safe_title +
         "</b><button id=\"play\">play</button><input id=\"time\" type=\"range\" min=\"0\" "
         "value=\"0\">"
         "<span id=\"clock\"></span><select id=\"speed\"><option>0.5</option><option "
         "selected>1</option>"
         "<option>2</option><option>5</option><option>10</option><option>50</option></select> x"
         "<label><input id=\"trails\" type=\"checkbox\" checked>trails</label>"
         "<label><input id=\"plans\" type=\"checkbox\" checked>plans</label>"
         "<label><input id=\"ranges\" type=\"checkbox\">ranges</label></div>"
         "<canvas id=\"map\"></canvas></div><div id=\"side\"><b style=\"padding:6px\">decisions "
         "and events</b>"
         "<ul id=\"log\"></ul></div>\n<script>const RUN = " +
         data + ";\n" + kPlayer + "</script></body></html>\n";
}

}  // namespace robocoop::experiments
