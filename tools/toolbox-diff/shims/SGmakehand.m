% SGhuman24DoF calls SGmakehand (lower-case h): forward to the toolbox's SGmakeHand.
function hand = SGmakehand(F)
  hand = SGmakeHand(F);
end
