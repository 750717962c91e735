// The three.js objects of one fit in the page of `wavefit view` (main.js): its bodies, markers,
// collision shapes and their placement at a frame, under a group in lab coordinates.

import * as THREE from 'three';
import { markerAt, poseAt, errorColor } from './data.js';

// One colour per fit (the first, the second), shared with the plot and the labels.
export const FIT_COLOURS = [0x8fb3d9, 0xe8a05c];
const GAP_COLOUR = 0x7a7a7a;

// Lab frame to three.js's y-up world: the group holding everything is turned so the lab's up
// axis becomes +y.
export function labRotation(up) {
  const q = new THREE.Quaternion();
  if (up === 2) q.setFromAxisAngle(new THREE.Vector3(1, 0, 0), -Math.PI / 2);
  else if (up === 0) q.setFromAxisAngle(new THREE.Vector3(0, 0, 1), Math.PI / 2);
  return q;
}

// A capsule from a to b (body frame), as three's capsule runs along y about its centre.
function capsule(a, b, radius, material) {
  const va = new THREE.Vector3(...a), vb = new THREE.Vector3(...b);
  const length = va.distanceTo(vb);
  const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(radius, Math.max(length, 1e-4), 4, 10), material);
  mesh.position.copy(va).add(vb).multiplyScalar(0.5);
  if (length > 1e-9) {
    mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), vb.clone().sub(va).normalize());
  }
  return mesh;
}

function collisionShape(shape, material) {
  let geometry;
  const turn = new THREE.Quaternion();
  if (shape.type === 'box') geometry = new THREE.BoxGeometry(...shape.size);
  else if (shape.type === 'sphere') geometry = new THREE.SphereGeometry(shape.radius, 16, 12);
  else {
    // URDF cylinders run along z, three's along y.
    geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 16);
    turn.setFromAxisAngle(new THREE.Vector3(1, 0, 0), Math.PI / 2);
  }
  const mesh = new THREE.Mesh(geometry, material);
  mesh.position.set(...shape.xyz);
  mesh.quaternion.set(...shape.quat).multiply(turn);
  return mesh;
}

// Everything drawn for one fit, under a group in lab coordinates.
export class FitView {
  constructor(fit, index, labGroup) {
    this.fit = fit;
    this.index = index;
    this.group = new THREE.Group();
    labGroup.add(this.group);
    const colour = FIT_COLOURS[index % FIT_COLOURS.length];
    this.bodyMaterial = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.6, metalness: 0.05 });
    this.jointMaterial = new THREE.MeshStandardMaterial({ color: 0xf2f2f2, roughness: 0.5 });
    this.shapeMaterial = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.8, transparent: true, opacity: 0.45 });
    this.model = new THREE.Group();
    this.group.add(this.model);
    this.bodies = fit.bodies.map((body) => {
      const g = new THREE.Group();
      // Bones always (a robot's collision primitives are often only contact spheres or a few
      // links), the URDF's primitives over them.
      for (const bone of body.bones) g.add(capsule(bone.a, bone.b, bone.radius, this.bodyMaterial));
      for (const shape of body.shapes) g.add(collisionShape(shape, this.shapeMaterial));
      if (body.joint !== null) g.add(new THREE.Mesh(new THREE.SphereGeometry(0.03, 12, 8), this.jointMaterial));
      this.model.add(g);
      return g;
    });

    this.markers = new THREE.Group();
    this.group.add(this.markers);
    const dotGeometry = new THREE.SphereGeometry(0.011, 10, 8);
    const ringGeometry = new THREE.RingGeometry(0.015, 0.022, 20);
    this.dotMaterial = new THREE.MeshBasicMaterial({ color: 0xffffff });
    this.ringMaterial = new THREE.MeshBasicMaterial({ color: colour, side: THREE.DoubleSide });
    this.gapMaterial = new THREE.MeshBasicMaterial({ color: GAP_COLOUR, side: THREE.DoubleSide, transparent: true, opacity: 0.8 });
    this.dots = [];
    this.rings = [];
    for (let j = 0; j < fit.numMarkers; ++j) {
      const dot = new THREE.Mesh(dotGeometry, this.dotMaterial);
      dot.userData = { fit: index, marker: j };
      const ring = new THREE.Mesh(ringGeometry, this.ringMaterial);
      ring.userData = { fit: index, marker: j };
      this.markers.add(dot, ring);
      this.dots.push(dot);
      this.rings.push(ring);
    }
    const lineGeometry = new THREE.BufferGeometry();
    lineGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(fit.numMarkers * 6), 3));
    lineGeometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(fit.numMarkers * 6), 3));
    this.lines = new THREE.LineSegments(lineGeometry, new THREE.LineBasicMaterial({ vertexColors: true }));
    this.lines.frustumCulled = false;
    this.markers.add(this.lines);
    this.frame = -1;
  }

  setFrame(k) {
    this.frame = k;
    const fit = this.fit;
    for (let b = 0; b < fit.numBodies; ++b) {
      const pose = poseAt(fit, k, b);
      this.bodies[b].position.set(...pose.position);
      this.bodies[b].quaternion.set(...pose.quaternion);
    }
    const positions = this.lines.geometry.attributes.position, colours = this.lines.geometry.attributes.color;
    for (let j = 0; j < fit.numMarkers; ++j) {
      const m = markerAt(fit, k, j);
      this.rings[j].position.set(...m.fitted);
      this.rings[j].material = m.measured ? this.ringMaterial : this.gapMaterial;
      this.dots[j].visible = m.measured !== null;
      const end = m.measured || m.fitted;
      if (m.measured) this.dots[j].position.set(...m.measured);
      positions.setXYZ(2 * j, ...m.fitted);
      positions.setXYZ(2 * j + 1, ...end);
      const c = m.error === null ? [0, 0, 0] : errorColor(m.error);
      colours.setXYZ(2 * j, ...c);
      colours.setXYZ(2 * j + 1, ...c);
    }
    positions.needsUpdate = true;
    colours.needsUpdate = true;
  }

  // Rings face the camera; their world orientation undoes the lab group's turn.
  faceCamera(camera, labQuaternion) {
    const q = labQuaternion.clone().invert().multiply(camera.quaternion);
    for (const ring of this.rings) ring.quaternion.copy(q);
  }

  // Points that bound what moves (joint origins and fitted markers), in lab coordinates.
  keyPoints() {
    const points = this.bodies.map((g) => g.position.clone());
    for (const ring of this.rings) points.push(ring.position.clone());
    return points;
  }
}
