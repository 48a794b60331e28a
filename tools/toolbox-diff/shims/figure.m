% No-op: SGhuman24DoF draws the hand it builds; this tool runs without graphics.
function varargout = figure(varargin)
  varargout = cell(1, nargout);
end
