% SGhuman24DoF calls SGmakefinger (lower-case f), which resolves only on a case-insensitive
% file system: forward to the toolbox's SGmakeFinger.
function finger = SGmakefinger(DHpars, base, q)
  finger = SGmakeFinger(DHpars, base, q);
end
