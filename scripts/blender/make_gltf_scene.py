# Writes data/meshes/blender_scene.{gltf,bin,glb}: Blender's default scene (cube, camera, light) and a
# smooth 16-segment UV sphere with a red material, as Blender's glTF exporter writes them.
# usage: blender -b --factory-startup -noaudio --python scripts/blender/make_gltf_scene.py -- data/meshes/blender_scene
# (Debian 12: apt-get install blender python3-numpy; Blender 3.4.1.)
import bpy, sys
# The default scene: cube, camera, light. Add a UV sphere with smooth shading and a red material,
# then export glTF (separate .gltf + .bin) and .glb.
bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8, radius=0.8, location=(2.2, 0, 0))
sphere = bpy.context.active_object
bpy.ops.object.shade_smooth()
mat = bpy.data.materials.new("Red")
mat.use_nodes = True
mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.8, 0.05, 0.05, 1)
sphere.data.materials.append(mat)
out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.export_scene.gltf(filepath=out + ".gltf", export_format='GLTF_SEPARATE', export_cameras=True, export_lights=True)
bpy.ops.export_scene.gltf(filepath=out + ".glb", export_format='GLB', export_cameras=True, export_lights=True)
