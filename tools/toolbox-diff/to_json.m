% to_json.m -- JSON text of a value: structs as objects, cell arrays as arrays, strings,
% logicals, numeric scalars as numbers and matrices as arrays of rows (vectors as flat
% arrays; a 1 x n row as a flat array, an n x 1 column as rows of one), every number with 17 significant digits (it reads back bit for bit), NaN and
% Inf as null. Octave 7's jsonencode is not used: it writes some numbers wrong
% (jsonencode([1e-17, -1 + 1e-16]) gives [0,0]).
function s = to_json(v)
  if ischar(v)
    s = ['"' escape(v) '"'];
  elseif isstruct(v) && numel(v) == 1
    k = fieldnames(v);
    parts = cell(1, numel(k));
    for i = 1:numel(k)
      parts{i} = ['"' escape(k{i}) '":' to_json(v.(k{i}))];
    end
    s = ['{' strjoin(parts, ',') '}'];
  elseif isstruct(v)
    s = to_json(num2cell(v));
  elseif iscell(v)
    parts = cellfun(@to_json, v(:)', 'UniformOutput', false);
    s = ['[' strjoin(parts, ',') ']'];
  elseif islogical(v) && isscalar(v)
    if v, s = 'true'; else, s = 'false'; end
  elseif isnumeric(v) || islogical(v)
    v = double(v);
    if isscalar(v)
      s = number(v);
    elseif rows(v) == 1 && ~isempty(v)
      s = ['[' strjoin(arrayfun(@number, v(:)', 'UniformOutput', false), ',') ']'];
    elseif isempty(v)
      % An empty matrix keeps its shape where it has rows (a basis with no column).
      if rows(v) > 0
        s = ['[' strjoin(repmat({'[]'}, 1, rows(v)), ',') ']'];
      else
        s = '[]';
      end
    else
      r = cell(1, rows(v));
      for i = 1:rows(v)
        r{i} = ['[' strjoin(arrayfun(@number, v(i, :), 'UniformOutput', false), ',') ']'];
      end
      s = ['[' strjoin(r, ',') ']'];
    end
  else
    s = 'null';
  end
end

function s = number(x)
  if ~isfinite(x)
    s = 'null';
  elseif x == round(x) && abs(x) < 1e15
    s = sprintf('%d', x);
  else
    s = sprintf('%.17g', x);
  end
end

function s = escape(t)
  s = strrep(strrep(t, '\', '\\'), '"', '\"');
  s = regexprep(s, '[\n\r\t]', ' ');
end
