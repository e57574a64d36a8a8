# Writes data/meshes/blender_textured.{glb,gltf,bin} and redgreen.png: a 2x2 plane half a unit up,
# its material's base colour an 8x2 image (red left half, green right), as Blender's glTF exporter
# writes a textured material: the .glb embeds the PNG, the .gltf names it.
# usage: blender -b --factory-startup -noaudio --python scripts/blender/make_gltf_textured.py -- data/meshes/blender_textured
import bpy, sys
bpy.ops.object.select_all(action='SELECT')
bpy.ops.object.delete()
bpy.ops.mesh.primitive_plane_add(size=2, location=(0, 0, 0.5))
plane = bpy.context.active_object
img = bpy.data.images.new("redgreen", width=8, height=2)
px = []
for y in range(2):
    for x in range(8):
        px += [1, 0, 0, 1] if x < 4 else [0, 1, 0, 1]
img.pixels = px
img.file_format = 'PNG'
img.pack()
mat = bpy.data.materials.new("Textured")
mat.use_nodes = True
nodes = mat.node_tree.nodes
tex = nodes.new("ShaderNodeTexImage")
tex.image = img
tex.interpolation = 'Closest'
mat.node_tree.links.new(tex.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
plane.data.materials.append(mat)
out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.export_scene.gltf(filepath=out + ".glb", export_format='GLB')
bpy.ops.export_scene.gltf(filepath=out + ".gltf", export_format='GLTF_SEPARATE')
