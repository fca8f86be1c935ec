// Load a .glb/.gltf with three.js's GLTFLoader, play the 'maxpath' animation with an
// AnimationMixer (LoopOnce, clampWhenFinished) and print every object node's world matrix at
// the given times. Usage: node sample_three.mjs FILE TIMES_JSON
import fs from 'node:fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [file, timesJson] = process.argv.slice(2);
const times = JSON.parse(fs.readFileSync(timesJson, 'utf8'));
const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);

const loader = new GLTFLoader();
loader.parse(buffer, '', (gltf) => {
  const scene = gltf.scene;
  const clip = gltf.animations.find((a) => a.name === 'maxpath');
  const mixer = new THREE.AnimationMixer(scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const world = scene.getObjectByName('World');
  const objects = world.children.filter((c) => !c.isMesh && !(c.children.length === 0 && c.geometry));
  const out = {};
  for (const o of world.children) out[o.name] = [];
  for (const t of times) {
    mixer.setTime(t);
    scene.updateMatrixWorld(true);
    for (const o of world.children) out[o.name].push(Array.from(o.matrixWorld.elements));
  }
  process.stdout.write(JSON.stringify({ duration: clip.duration, objects: out }));
}, (err) => { console.error(String(err)); process.exit(1); });
