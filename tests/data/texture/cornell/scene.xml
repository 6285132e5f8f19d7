<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box of tests/data/cornell with its back wall textured
     (checker.png, sRGB, bilinear), made by bench/mitsuba/mitsuba_texture.py. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>
    <default name="res" value="64"/>
    <integrator type="path">
        <integer name="max_depth" value="64"/>
        <integer name="rr_depth" value="5"/>
        <boolean name="hide_emitters" value="false"/>
    </integrator>
    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="39.3077"/>
        <float name="near_clip" value="1"/>
        <float name="far_clip" value="10000"/>
        <transform name="to_world">
            <lookat origin="278, 273, -800" target="278, 273, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <string name="pixel_format" value="rgb"/>
            <string name="component_format" value="float32"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="bsdf_white"><rgb name="reflectance" value="0.725, 0.71, 0.68"/></bsdf>
    <bsdf type="diffuse" id="bsdf_red"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf>
    <bsdf type="diffuse" id="bsdf_green"><rgb name="reflectance" value="0.14, 0.45, 0.091"/></bsdf>
    <bsdf type="diffuse" id="bsdf_light"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <bsdf type="diffuse" id="bsdf_back">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="checker.png"/>
            <string name="filter_type" value="bilinear"/>
            <string name="wrap_mode" value="repeat"/>
            <boolean name="raw" value="false"/>
        </texture>
    </bsdf>
    <shape type="obj" id="floor_ceiling_white">
        <string name="filename" value="floor_ceiling_white.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_white"/>
    </shape>
    <shape type="obj" id="back_wall">
        <string name="filename" value="back_wall.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_back"/>
    </shape>
    <shape type="obj" id="left_wall_red">
        <string name="filename" value="left_wall_red.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_red"/>
    </shape>
    <shape type="obj" id="right_wall_green">
        <string name="filename" value="right_wall_green.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_green"/>
    </shape>
    <shape type="obj" id="light">
        <string name="filename" value="light.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_light"/>
        <emitter type="area"><rgb name="radiance" value="17, 12, 4"/></emitter>
    </shape>
    <shape type="obj" id="short_block_white">
        <string name="filename" value="short_block_white.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_white"/>
    </shape>
    <shape type="obj" id="tall_block_white">
        <string name="filename" value="tall_block_white.obj"/>
        <boolean name="face_normals" value="true"/>
        <ref id="bsdf_white"/>
    </shape>
</scene>
