export {
  AmbientLight, ArrowHelper, AxesHelper, BufferAttribute, BufferGeometry, Color, DirectionalLight,
  DoubleSide, EdgesGeometry, Float32BufferAttribute, Group, LineBasicMaterial, LineSegments, Matrix4,
  Mesh, MeshBasicMaterial, MeshLambertMaterial, MeshStandardMaterial, PerspectiveCamera, Quaternion,
  Scene, SphereGeometry, Vector3, WebGLRenderer, Box3, Sphere, InstancedMesh, Object3D, CylinderGeometry,
  ConeGeometry, Line, Sprite, SpriteMaterial, CanvasTexture, Raycaster, Vector2, REVISION
} from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
