// The shared page's script (a file of its own: the page's Content-Security-Policy runs no inline
// script).
// The viewer takes an absolute URL (?url=): each recording's is resolved against this page.
const recordings = JSON.parse(document.getElementById("recording-list").textContent);
const viewer = document.getElementById("viewer");
const buttons = document.getElementById("recordings");
function viewerUrl(path) {
  const absolute = new URL(path, window.location.href).href;
  // The dark theme the recordings' colours are chosen for, whatever the browser's own.
  return "viewer/index.html?url=" + encodeURIComponent(absolute) + "&persist=0&hide_welcome_screen&theme=dark";
}
function show(index) {
  const r = recordings[index];
  viewer.src = viewerUrl(r.path);
  document.getElementById("viewer-full").href = viewerUrl(r.path);
  document.getElementById("viewer-file").href = r.path;
  for (const b of buttons.children) b.setAttribute("aria-pressed", b.dataset.index == index ? "true" : "false");
}
recordings.forEach((r, i) => {
  const b = document.createElement("button");
  b.textContent = r.name;
  b.dataset.index = i;
  b.onclick = () => show(i);
  buttons.appendChild(b);
});
// A report's links to its recordings open them here.
for (const a of document.querySelectorAll("main a[href$='.rrd']")) {
  const i = recordings.findIndex(r => r.path === a.getAttribute("href"));
  if (i >= 0) a.onclick = (e) => { e.preventDefault(); show(i); viewer.scrollIntoView({ behavior: "smooth" }); };
}
if (recordings.length > 0) show(0);
else document.getElementById("viewer-section").hidden = true;
