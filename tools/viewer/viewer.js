// The interactive 3D view of report.html: three.js with GLTFLoader and OrbitControls over the
// very bytes of scene.glb (embedded base64 in the page). Bundled by tools/build_viewer.sh into
// wrenchplan/report/assets/viewer.min.js, which defines the global `WrenchplanViewer`.
//
// WrenchplanViewer.mount(root, glbBase64): root is the viewer's <div>; it holds a
// .wp-canvas <div>, a .wp-layers <div> (one checkbox per layer is added there) and a
// .wp-reset <button>. Layers: the children of the glTF scene's root (descending through a single
// empty wrapper node): the named group nodes of scene.glb ("robot q*", "polytopes", ...), or
// each top-level node of a flat scene, nodes named `name_<digits>` sharing one checkbox
// (`link_*`). The label is the node's name as written in the file. Nothing is fetched: the
// scene is parsed from an ArrayBuffer, the page renders on demand (no animation loop).
// When done, root.dataset.ready = "1" (or root.dataset.error = the message).

import {
  Box3, Color, DirectionalLight, HemisphereLight, PerspectiveCamera, Scene, Sphere, Vector3, WebGLRenderer,
} from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const BACKGROUND = 0xf4f6f9;
// seen from the front right and above, in three.js's Y-up frame (world Z-up turned by scene.glb's root)
const VIEW_DIRECTION = new Vector3(1.0, 0.75, 1.35).normalize();

function decode(base64) {
  const bin = atob(base64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

function layerRoot(scene) {
  let node = scene;
  while (node.children.length === 1 && !node.isMesh && node.children[0].children.length > 0
         && !node.children[0].isMesh) {
    node = node.children[0];
  }
  return node;
}

function layers(root) {
  const out = new Map();
  root.children.forEach((child, i) => {
    const name = (child.userData && child.userData.name) || child.name || `node ${i}`;
    const key = /_\d+$/.test(name) && !child.children.some((c) => !c.isMesh) ? name.replace(/_\d+$/, "_*") : name;
    if (!out.has(key)) out.set(key, []);
    out.get(key).push(child);
  });
  return out;
}

function fit(camera, controls, scene) {
  const box = new Box3().setFromObject(scene);
  const sphere = box.getBoundingSphere(new Sphere());
  const r = Math.max(sphere.radius, 1e-3);
  const d = r / Math.sin((camera.fov * Math.PI) / 360) * 0.85;
  camera.near = d / 100;
  camera.far = d * 100;
  camera.position.copy(sphere.center).addScaledVector(VIEW_DIRECTION, d);
  camera.updateProjectionMatrix();
  controls.target.copy(sphere.center);
  controls.update();
}

function mount(root, glbBase64) {
  try {
    const holder = root.querySelector(".wp-canvas");
    const width = holder.clientWidth || 900;
    const height = holder.clientHeight || 600;
    const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(width, height);
    renderer.setClearColor(new Color(BACKGROUND), 1);
    holder.appendChild(renderer.domElement);
    const scene = new Scene();
    const camera = new PerspectiveCamera(40, width / height, 0.01, 100);
    scene.add(new HemisphereLight(0xffffff, 0x8a8a8a, 1.6));
    const headlight = new DirectionalLight(0xffffff, 1.6);
    headlight.position.set(0.3, 0.6, 1.0);
    camera.add(headlight);
    scene.add(camera);
    const controls = new OrbitControls(camera, renderer.domElement);
    const render = () => renderer.render(scene, camera);
    controls.addEventListener("change", render);
    new GLTFLoader().parse(decode(glbBase64), "", (gltf) => {
      scene.add(gltf.scene);
      fit(camera, controls, gltf.scene);
      const home = { position: camera.position.clone(), target: controls.target.clone() };
      const panel = root.querySelector(".wp-layers");
      layers(layerRoot(gltf.scene)).forEach((objects, name) => {
        const label = document.createElement("label");
        const box = document.createElement("input");
        box.type = "checkbox";
        box.checked = true;
        box.dataset.layer = name;
        box.addEventListener("change", () => {
          objects.forEach((o) => { o.visible = box.checked; });
          render();
        });
        label.appendChild(box);
        label.appendChild(document.createTextNode(" " + name));
        panel.appendChild(label);
      });
      root.querySelector(".wp-reset").addEventListener("click", () => {
        camera.position.copy(home.position);
        controls.target.copy(home.target);
        controls.update();
        render();
      });
      render();
      root.dataset.ready = "1";
    }, (err) => fail(root, err));
  } catch (err) {
    fail(root, err);
  }
}

function fail(root, err) {
  root.dataset.error = String((err && err.message) || err);
  const note = document.createElement("p");
  note.textContent = "The 3D view could not be drawn (" + root.dataset.error + "; it needs WebGL): "
    + "open scene.glb in a glTF viewer instead.";
  root.appendChild(note);
}

export { mount };
