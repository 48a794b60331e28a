% run_cases.m -- for each scene file scenes/NAME.json, writes cases/NAME.json in the
% reference cases' form ({name, description, tags, scene, expect}), expect from sg_case.
% Usage (Octave): run_cases(scene_dir, case_dir)
function run_cases(scene_dir, case_dir)
  files = dir(fullfile(scene_dir, '*.json'));
  if ~exist(case_dir, 'dir'), mkdir(case_dir); end
  for i = 1:numel(files)
    name = files(i).name(1:end-5);
    text = fileread(fullfile(scene_dir, files(i).name));
    doc = jsondecode(text, 'makeValidName', false);
    try
      e = sg_case(doc);
    catch ex
      printf('%s: the build failed: %s\n', name, ex.message);
      continue;
    end
    out = struct('name', name, 'description', 'random scene run by tools/toolbox-diff', ...
                 'tags', {{'random'}}, 'scene', 'SCENE_PLACEHOLDER', 'expect', e);
    js = to_json(out);
    js = strrep(js, '"SCENE_PLACEHOLDER"', strtrim(text));
    fid = fopen(fullfile(case_dir, [name '.json']), 'w');
    fputs(fid, js);
    fclose(fid);
  end
end
