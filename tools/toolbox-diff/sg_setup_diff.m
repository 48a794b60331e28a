% sg_setup_diff.m -- SynGrasp 2.2 (commit ede1117, exported to ROOT) on the Octave path
% without its GUI and examples folders (examples/Basic/example.m shadows Octave's own
% `example`) and the Vizzy files, then this tool's shims ahead of it.
function sg_setup_diff(root)
  warning('off', 'Octave:shadowed-function');
  warning('off', 'Octave:data-file-in-path');
  % Octave's notes on the toolbox's MATLAB-style | and &: not the toolbox's warnings.
  warning('off', 'Octave:possible-matlab-short-circuit-operator');
  dirs = strsplit(genpath(root), pathsep);
  keep = dirs(cellfun(@(d) ~isempty(d) && isempty(strfind(d, [filesep 'GUI'])) ...
                      && isempty(strfind(d, [filesep 'examples'])) && isempty(strfind(d, 'Vizzy')), dirs));
  addpath(strjoin(keep, pathsep));
  here = fileparts(mfilename('fullpath'));
  addpath(fullfile(here, 'shims'));
end
