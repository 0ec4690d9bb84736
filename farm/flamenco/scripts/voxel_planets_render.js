// SPDX-License-Identifier: GPL-3.0-or-later
//
// Voxel Planets Render: a Flamenco job type for scenes with Voxel Planets. Like Flamenco's own
// "Simple Blender Render" it renders a frame range in chunks of frames; first, one task fills the
// planets' chunk cache (bpy.ops.planet.fill_cache) with every chunk the frames' renders need, and the
// render tasks depend on it, so no two workers generate the same chunk. The cache folder is the
// scene's Cache Folder (for a farm, a folder on the shared storage such as //planet_cache).
//
// Install: copy this file into the `scripts` folder beside the flamenco-manager executable (make the
// folder if missing) and restart the Manager; the job type is "voxel-planets-render".

const JOB_TYPE = {
    label: "Voxel Planets Render",
    description: "Fill the planets' shared chunk cache once, then render a sequence of frames",
    settings: [
        { key: "frames", type: "string", required: true,
          eval: "f'{C.scene.frame_start}-{C.scene.frame_end}'",
          evalInfo: { showLinkButton: true, description: "Scene frame range" },
          description: "Frame range to render. Examples: '47', '1-30', '3, 5-10, 47-327'" },
        { key: "chunk_size", type: "int32", default: 1, visible: "submission",
          description: "Number of frames to render in one Blender render task" },
        { key: "fill_cache", type: "bool", default: true, visible: "submission",
          description: "First fill the planets' chunk cache for every frame, in one task the renders wait for" },
        { key: "render_output_root", type: "string", subtype: "dir_path", required: true, visible: "submission",
          description: "Base directory of where render output is stored. Will have some job-specific parts appended to it" },
        { key: "add_path_components", type: "int32", required: true, default: 0, propargs: {min: 0, max: 32},
          visible: "submission",
          description: "Number of path components of the current blend file to use in the render output path" },
        { key: "render_output_path", type: "string", subtype: "file_path", editable: false,
          eval: "str(Path(abspath(settings.render_output_root), last_n_dir_parts(settings.add_path_components), jobname, '{timestamp}', '######'))",
          description: "Final file path of where render output will be saved" },
        { key: "blendfile", type: "string", required: true, description: "Path of the Blend file to render", visible: "web" },
        { key: "format", type: "string", required: true, eval: "C.scene.render.image_settings.file_format", visible: "web" },
        { key: "image_file_extension", type: "string", required: true, eval: "C.scene.render.file_extension", visible: "hidden",
          description: "File extension used when rendering images" },
        { key: "scene", type: "string", required: true, eval: "C.scene.name", visible: "web",
          description: "Name of the scene to render." },
    ]
};

const videoFormats = ['FFMPEG', 'AVI_RAW', 'AVI_JPEG'];

// As Simple Blender Render: rescheduled tasks do not overwrite frames already rendered.
const py_render_settings = `
import bpy
r = bpy.context.scene.render
r.use_file_extension = True
r.use_overwrite = False
r.use_placeholder = False
`;

function compileJob(job) {
    const settings = job.settings;
    if (videoFormats.indexOf(settings.format) >= 0) {
        throw `This job type only renders images, and not "${settings.format}"`;
    }
    const renderOutput = renderOutputPath(job);
    settings.render_output_path = renderOutput;
    const renderDir = path.dirname(renderOutput);
    const fillTask = settings.fill_cache ? authorFillTask(settings) : null;
    if (fillTask) {
        job.addTask(fillTask);
    }
    for (const rt of authorRenderTasks(settings, renderDir, renderOutput)) {
        if (fillTask) {
            rt.addDependency(fillTask);
        }
        job.addTask(rt);
    }
}

function renderOutputPath(job) {
    let path = job.settings.render_output_path;
    if (!path) {
        throw "no render_output_path setting!";
    }
    return path.replace(/{([^}]+)}/g, (match, group0) => {
        switch (group0) {
        case "timestamp":
            return formatTimestampLocal(job.created);
        default:
            return match;
        }
    });
}

// Blender on the job's file and scene, with `args` after them.
function blenderCommand(settings, args, frames) {
    return author.Command("blender-render", {
        exe: "{blender}",
        exeArgs: "{blenderArgs}",
        argsBefore: [],
        blendfile: settings.blendfile,
        args: (settings.scene ? ["--scene", settings.scene] : []).concat(args),
    }, frames);
}

function authorFillTask(settings) {
    const frames = `${settings.frames}`.replace(/[^0-9,\- ]/g, "");  // only frame numbers reach Python
    const task = author.Task("fill-chunk-cache", "blender");
    task.addCommand(blenderCommand(settings, [
        "--python-exit-code", "1",
        "--python-expr",
        `import bpy; assert bpy.ops.planet.fill_cache(frames='${frames}') == {'FINISHED'}, 'chunk cache not filled'`,
    ]));
    return task;
}

function authorRenderTasks(settings, renderDir, renderOutput) {
    let renderTasks = [];
    for (let chunk of frameChunker(settings.frames, settings.chunk_size)) {
        const task = author.Task(`render-${chunk}`, "blender");
        task.addCommand(blenderCommand(settings, [
            "--python-expr", py_render_settings.trim().split("\n").join("; "),
            "--render-output", path.join(renderDir, path.basename(renderOutput)),
            "--render-format", settings.format,
            "--render-frame", chunk.replaceAll("-", ".."),
        ], frameCount(chunk)));
        renderTasks.push(task);
    }
    return renderTasks;
}
